// Feeds arbitrary bytes to the submission checker as a zip archive (written to a temporary file,
// as libzip reads archives from files). The only acceptable outcomes are a list of problems or a
// monolss::Error; crashes, sanitizer reports and other exceptions are findings.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "monolss/core/error.h"
#include "monolss/core/submission.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/monolss_submission_fuzz." + std::to_string(::getpid()) + ".zip";
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return 0;
  std::fwrite(data, 1, size, file);
  std::fclose(file);
  try {
    monolss::CheckSubmissionZip(path, {"000000", "000001", "000002"});
  } catch (const monolss::Error&) {
  }
  std::remove(path.c_str());
  return 0;
}
