#include "monolss/core/output_file.h"

#include <filesystem>

#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"

namespace monolss {

void CheckReplaceable(const std::string& what, const std::string& path,
                      const std::function<bool(const std::string& bytes)>& is_earlier_output, bool overwrite) {
  if (path.empty() || overwrite || !std::filesystem::is_regular_file(path)) return;  // other kinds: RunPaths
  std::string bytes;
  try {
    bytes = ReadTextFile(path);
  } catch (const Error&) {
    // Unreadable or huge: not an earlier output of ours.
  }
  if (!is_earlier_output(bytes)) {
    throw Error(what + " " + path + ": the file there is not an earlier output of this kind (it may be yours): "
                "choose another path, or pass --overwrite to replace it");
  }
}

bool IsJsonOfSchema(const std::string& bytes, const std::string& schema) {
  return !bytes.empty() && bytes[0] == '{' && bytes.find("\"schema\": \"" + schema + "\"") != std::string::npos;
}

bool IsZipArchive(const std::string& bytes) {
  return bytes.rfind("PK\x03\x04", 0) == 0 || bytes.rfind("PK\x05\x06", 0) == 0;
}

}  // namespace monolss
