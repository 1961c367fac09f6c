#include "monolss/core/output_file.h"

#include <filesystem>
#include <fstream>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"

namespace monolss {
namespace {

constexpr std::streamsize kHeadBytes = std::streamsize{4} << 20;

std::string FileHead(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(kHeadBytes, '\0');
  in.read(head.data(), kHeadBytes);
  head.resize(in.gcount() > 0 ? static_cast<size_t>(in.gcount()) : 0);
  return head;
}

}  // namespace

void CheckReplaceable(const std::string& what, const std::string& path,
                      const std::function<bool(const std::string& head)>& is_earlier_output, bool overwrite) {
  if (path.empty()) return;
  RemoveStaleTemporaries(path);
  // Other kinds of entries (directories, FIFOs) are RunPaths' to refuse.
  if (overwrite || !std::filesystem::is_regular_file(path)) return;
  if (!is_earlier_output(FileHead(path))) {
    throw Error(what + " " + path + ": the file there is not an earlier output of this kind (it may be yours): "
                "choose another path, or pass --overwrite to replace it");
  }
}

bool IsJsonOfSchema(const std::string& head, const std::string& schema) {
  return !head.empty() && head[0] == '{' && head.find("\"schema\": \"" + schema + "\"") != std::string::npos;
}

bool IsZipArchive(const std::string& head) {
  return head.rfind("PK\x03\x04", 0) == 0 || head.rfind("PK\x05\x06", 0) == 0;
}

bool IsPicture(const std::string& head) {
  return head.rfind("\x89PNG\r\n\x1a\n", 0) == 0 || head.rfind("\xff\xd8\xff", 0) == 0;
}

bool IsVideoFile(const std::string& head) {
  const bool avi = head.size() >= 12 && head.compare(0, 4, "RIFF") == 0 && head.compare(8, 4, "AVI ") == 0;
  const bool mp4 = head.size() >= 8 && head.compare(4, 4, "ftyp") == 0;
  const bool matroska = head.rfind("\x1a\x45\xdf\xa3", 0) == 0;
  return avi || mp4 || matroska;
}

}  // namespace monolss
