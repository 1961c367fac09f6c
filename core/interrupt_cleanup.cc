#include "monolss/core/interrupt_cleanup.h"

#include <signal.h>

#include <cerrno>
#include <filesystem>
#include <mutex>
#include <set>

namespace monolss {
namespace {

std::mutex& RegistryMutex() {
  static std::mutex mutex;
  return mutex;
}

std::set<std::string>& Registry() {
  static std::set<std::string> paths;
  return paths;
}

}  // namespace

bool CreateTemporaryPath(const std::string& path, const std::function<bool()>& create) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry().insert(path);
  if (create()) return true;
  Registry().erase(path);
  return false;
}

void RegisterTemporaryPath(const std::string& path) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry().insert(path);
}

void UnregisterTemporaryPath(const std::string& path) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry().erase(path);
}

void RemoveTemporaryPaths() {
  // Never unlocked: the process exits next, and no thread may create a temporary path meanwhile.
  RegistryMutex().lock();
  for (const std::string& path : Registry()) {
    // Renamed first, so that threads still writing by path fail instead of refilling it.
    const std::string doomed = path + ".removing";
    std::error_code error;
    std::filesystem::rename(path, doomed, error);
    const std::string& target = error ? path : doomed;
    for (int attempt = 0; attempt < 3; ++attempt) {
      std::filesystem::remove_all(target, error);
      if (!error) break;
    }
  }
  Registry().clear();
}

bool ProcessIsGone(const std::string& pid_text) {
  if (pid_text.empty() || pid_text.size() > 9 || pid_text.find_first_not_of("0123456789") != std::string::npos) {
    return false;
  }
  return ::kill(std::stoi(pid_text), 0) != 0 && errno == ESRCH;
}

}  // namespace monolss
