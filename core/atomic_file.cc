#include "monolss/core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "monolss/core/error.h"
#include "monolss/core/interrupt_cleanup.h"

namespace monolss {

namespace fs = std::filesystem;

std::string TemporarySibling(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  const std::string name = p.stem().string() + ".tmp." + std::to_string(::getpid()) + "." +
                           std::to_string(counter.fetch_add(1)) + p.extension().string();
  return (p.parent_path() / name).string();
}

void RemoveStaleTemporaries(const std::string& path) {
  const fs::path p(path);
  const std::string prefix = p.stem().string() + ".tmp.";
  std::error_code error;
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  for (const auto& entry : fs::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || entry.is_directory(error)) continue;
    const std::string pid = name.substr(prefix.size(), name.find('.', prefix.size()) - prefix.size());
    if (ProcessIsGone(pid)) fs::remove(entry.path(), error);
  }
}

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  const std::string temporary = TemporarySibling(path);
  std::FILE* file = nullptr;
  if (!CreateTemporaryPath(temporary, [&] { return (file = std::fopen(temporary.c_str(), "wb")) != nullptr; })) {
    throw Error(path + ": cannot write (" + std::strerror(errno) + ")");
  }
  const bool written = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed || std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    UnregisterTemporaryPath(temporary);
    throw Error(path + ": cannot write (" + reason + ")");
  }
  UnregisterTemporaryPath(temporary);
}

void EnsureDirectory(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec || !std::filesystem::is_directory(path)) {
    throw Error(path + ": cannot create directory" + (ec ? " (" + ec.message() + ")" : ""));
  }
}

}  // namespace monolss
