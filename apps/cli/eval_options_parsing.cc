#include "apps/cli/eval_options_parsing.h"

#include <sstream>

#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"

namespace monolss::apps {
namespace {

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, separator)) {
    const std::vector<std::string_view> fields = SplitFields(part);
    if (fields.size() != 1) throw Error("'" + text + "': empty or blank-separated entry");
    parts.emplace_back(fields[0]);
  }
  return parts;
}

std::array<double, 3> ParseTriple(const std::string& text) {
  const std::vector<std::string> parts = Split(text, ',');
  if (parts.size() != 3) {
    throw Error("--overlaps '" + text + "': expected three values 2D,BEV,3D");
  }
  std::array<double, 3> values;
  const TextLocation where{"--overlaps", 0};
  for (int i = 0; i < 3; ++i) values[i] = ParseFiniteDouble(parts[i], where, "value");
  return values;
}

}  // namespace

std::string DefaultClassesText() {
  std::string text;
  for (const std::string& name : pipeline::ClassOverlaps().classes) text += (text.empty() ? "" : ",") + name;
  return text;
}

std::string DefaultOverlapsText() { return pipeline::ClassOverlaps().set; }

pipeline::ClassOverlaps ParseClassOverlaps(const std::string& classes, const std::string& overlaps) {
  pipeline::ClassOverlaps result;
  result.classes = Split(classes, ',');
  if (overlaps == "official" || overlaps == "loose") {
    result.set = overlaps;
  } else if (overlaps.find(':') == std::string::npos) {
    result.all = ParseTriple(overlaps);
  } else {
    for (const std::string& entry : Split(overlaps, ';')) {
      const size_t colon = entry.find(':');
      if (colon == std::string::npos) throw Error("--overlaps '" + entry + "': expected Class:A,B,C");
      result.per_class.emplace_back(entry.substr(0, colon), ParseTriple(entry.substr(colon + 1)));
    }
  }
  return result;
}

}  // namespace monolss::apps
