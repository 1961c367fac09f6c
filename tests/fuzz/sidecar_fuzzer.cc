// Feeds arbitrary bytes to the detection reader as the sidecar JSON of a fixed, valid result file
// of two objects. The only acceptable outcomes are detections or a monolss::Error (never a JSON
// library exception, a crash or a sanitizer report).
#include <cstddef>
#include <cstdint>
#include <string>

#include "monolss/core/detection.h"
#include "monolss/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string kResult =
      "Car -1 -1 0.5 10 20 110 80 1.5 1.6 3.9 2 1.7 33.5 0.4 0.7\n"
      "Pedestrian -1 -1 0.1 300 40 330 120 1.7 0.6 0.8 -4 1.6 18.2 1.2 0.3\n";
  const std::string sidecar(reinterpret_cast<const char*>(data), size);
  try {
    monolss::ParseDetections(kResult, "fuzz/000001.txt", &sidecar, "fuzz/000001.json");
  } catch (const monolss::Error&) {
  }
  return 0;
}
