// Feeds arbitrary bytes to the torch.save reader (zip and legacy formats, the pickle machine).
// Acceptable outcomes: a parse or a monolss::Error.
#include <cstddef>
#include <cstdint>
#include <string>

#include "monolss/core/error.h"
#include "monolss/nn/torchio/torch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const monolss::torchio::TorchFile file =
        monolss::torchio::ParseTorchFile(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    (void)file;
  } catch (const monolss::Error&) {
  }
  return 0;
}
