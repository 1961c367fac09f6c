// Helpers shared by the tests: the ../shared data directory and scratch directories.
#pragma once

#include <functional>
#include <string>

#include <gtest/gtest.h>

namespace monolss::testing {

// The shared data directory (KITTI labels, predictions, fixtures), or "" when it is absent.
// MONOLSS_SHARED_DIR in the environment overrides the build-time default.
std::string SharedDir();

// A fresh directory under the system temp dir, removed with its contents on destruction.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }
  // Writes a file relative to the directory (parents created) and returns its path.
  std::string Write(const std::string& relative, const std::string& contents) const;

 private:
  std::string path_;
};

std::string ReadFile(const std::string& path);

// The message of the monolss::Error that f throws, or "(no error)".
std::string ErrorMessageOf(const std::function<void()>& f);

}  // namespace monolss::testing

// Skips the current test, saying why, when ../shared is not present.
#define MONOLSS_REQUIRE_SHARED()                                                 \
  do {                                                                           \
    if (::monolss::testing::SharedDir().empty()) {                               \
      GTEST_SKIP() << "SKIPPED: the shared data directory (../shared) is absent"; \
    }                                                                            \
  } while (0)
