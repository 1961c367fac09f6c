#include "tests/core/test_support.h"

#include "monolss/core/error.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace monolss::testing {

std::string SharedDir() {
  const char* env = std::getenv("MONOLSS_SHARED_DIR");
  const std::string dir = env ? env : MONOLSS_SHARED_DIR;
  return fs::is_directory(dir + "/kitti/training/label_2") ? dir : "";
}

ScratchDir::ScratchDir() {
  std::string pattern = (fs::temp_directory_path() / "monolss-test-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string ScratchDir::Write(const std::string& relative, const std::string& contents) const {
  const fs::path path = fs::path(path_) / relative;
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << contents;
  return path.string();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::string ErrorMessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace monolss::testing
