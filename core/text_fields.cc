#include "monolss/core/text_fields.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace monolss {

std::vector<std::string_view> SplitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  constexpr std::string_view kUtf8ByteOrderMark = "\xEF\xBB\xBF";  // written by some editors
  size_t start = text.substr(0, 3) == kUtf8ByteOrderMark ? 3 : 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

static bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

bool IsBlank(std::string_view line) {
  for (char c : line) {
    if (!IsSpace(c)) return false;
  }
  return true;
}

double ParseFiniteDouble(std::string_view text, const TextLocation& where,
                         std::string_view field) {
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double value = 0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value, std::chars_format::general);
  if (digits.empty() || ec == std::errc::invalid_argument || ptr != end) {
    ThrowFieldError(where, field, text, "is not a number");
  }
  if (ec == std::errc::result_out_of_range) {
    const double nearest = std::strtod(std::string(digits).c_str(), nullptr);
    ThrowFieldError(where, field, text,
                    std::fabs(nearest) < 1 ? "is too close to zero for a double (it underflows); write 0"
                                           : "is too large for a double (it overflows)");
  }
  if (!std::isfinite(value)) ThrowFieldError(where, field, text, "is not a finite number");
  return value;
}

int ParseIntegral(std::string_view text, const TextLocation& where, std::string_view field) {
  const double value = ParseFiniteDouble(text, where, field);
  if (value != std::floor(value) || std::fabs(value) > 1e9) {
    ThrowFieldError(where, field, text, "is not an integer");
  }
  return static_cast<int>(value);
}

bool HasControlCharacter(std::string_view text) {
  for (const char c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return true;
  }
  return false;
}

std::string EscapedName(std::string_view text) {
  std::string escaped = "'";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      static const char kHex[] = "0123456789abcdef";
      escaped += {'\\', 'x', kHex[byte >> 4], kHex[byte & 15]};
    } else {
      escaped += c;
    }
  }
  return escaped + "'";
}

std::string SpecialFileProblem(const std::string& path) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (std::filesystem::is_directory(status)) return "a directory, not a file";
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    return "not a regular file (a FIFO, device or socket)";
  }
  return "";
}

std::string ReadTextFile(const std::string& path, size_t max_bytes) {
  if (const std::string problem = SpecialFileProblem(path); !problem.empty()) throw Error(path + ": " + problem);
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw Error(path + ": cannot open file for reading");
  std::string text;
  char buffer[1 << 14];
  size_t got = 0;
  while (text.size() <= max_bytes && (got = std::fread(buffer, 1, sizeof(buffer), file)) > 0) text.append(buffer, got);
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) throw Error(path + ": read error");
  if (text.size() > max_bytes) {
    throw Error(path + ": larger than " + std::to_string(max_bytes >> 10) + " kB, more than a file of its kind can be");
  }
  return text;
}

}  // namespace monolss
