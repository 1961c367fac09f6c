#include "apps/video/file_kinds.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace monolss::apps {

std::string LowercaseExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool IsImageFileName(const std::string& path) {
  const std::string ext = LowercaseExtension(path);
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

bool IsVideoFileName(const std::string& path) {
  const std::string ext = LowercaseExtension(path);
  return ext == ".avi" || ext == ".mp4" || ext == ".mkv";
}

}  // namespace monolss::apps
