#include "monolss/core/error.h"

namespace monolss {
namespace {

std::string Prefix(const TextLocation& where) {
  std::string prefix = where.file.empty() ? std::string("<input>") : where.file;
  if (where.line > 0) prefix += ":" + std::to_string(where.line);
  return prefix + ": ";
}

// Keeps messages readable when the offending text is huge or binary.
std::string Printable(std::string_view text) {
  constexpr size_t kMaxChars = 40;
  std::string out;
  for (char c : text.substr(0, kMaxChars)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  if (text.size() > kMaxChars) out += "...";
  return out;
}

}  // namespace

void ThrowFieldError(const TextLocation& where, std::string_view field, std::string_view text,
                     std::string_view problem) {
  throw Error(Prefix(where) + "field " + std::string(field) + ": '" + Printable(text) + "' " +
              std::string(problem));
}

void ThrowLineError(const TextLocation& where, std::string_view problem) {
  throw Error(Prefix(where) + std::string(problem));
}

}  // namespace monolss
