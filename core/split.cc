#include "monolss/core/split.h"

#include <cstdio>
#include <set>

#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"

namespace monolss {

std::string FormatFrameId(long number) {
  char id[24];
  std::snprintf(id, sizeof(id), "%06ld", number);
  return id;
}

std::vector<std::string> ParseSplit(std::string_view text, const std::string& source) {
  std::vector<std::string> ids;
  std::set<std::string_view> seen;
  const std::vector<std::string_view> lines = SplitLines(text);
  for (size_t n = 0; n < lines.size(); ++n) {
    if (IsBlank(lines[n])) continue;
    const TextLocation where{source, static_cast<int>(n + 1)};
    const std::vector<std::string_view> fields = SplitFields(lines[n]);
    if (fields.size() != 1) ThrowLineError(where, "expected one frame id per line");
    for (char c : fields[0]) {
      if (c < '0' || c > '9') ThrowFieldError(where, "id", fields[0], "is not a frame id (digits)");
    }
    if (!seen.insert(fields[0]).second) ThrowFieldError(where, "id", fields[0], "appears twice");
    ids.emplace_back(fields[0]);
  }
  return ids;
}

std::vector<std::string> ReadSplitFile(const std::string& path) {
  return ParseSplit(ReadTextFile(path), path);
}

}  // namespace monolss
