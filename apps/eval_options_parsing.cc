#include "apps/eval_options_parsing.h"

#include <strings.h>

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

std::vector<eval::EvalClass> ParseEvalClasses(const std::string& classes, const std::string& overlaps) {
  const eval::OverlapSet set = overlaps == "loose" ? eval::OverlapSet::kLoose : eval::OverlapSet::kOfficial;
  std::vector<eval::EvalClass> result;
  for (const std::string& name : Split(classes, ',')) {
    try {
      result.push_back(eval::MakeEvalClass(name, set));
    } catch (const Error& e) {
      throw Error(std::string("--classes: ") + e.what());
    }
  }
  if (overlaps == "official" || overlaps == "loose") return result;

  if (overlaps.find(':') == std::string::npos) {
    const std::array<double, 3> all = ParseTriple(overlaps);
    for (eval::EvalClass& c : result) c.min_overlap = all;
    return result;
  }
  for (const std::string& entry : Split(overlaps, ';')) {
    const size_t colon = entry.find(':');
    if (colon == std::string::npos) throw Error("--overlaps '" + entry + "': expected Class:A,B,C");
    const std::string name = entry.substr(0, colon);
    bool found = false;
    for (eval::EvalClass& c : result) {
      if (strcasecmp(c.name.c_str(), name.c_str()) == 0) {
        c.min_overlap = ParseTriple(entry.substr(colon + 1));
        found = true;
      }
    }
    if (!found) throw Error("--overlaps: class '" + name + "' is not among --classes");
  }
  return result;
}

}  // namespace monolss::apps
