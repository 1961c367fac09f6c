// Feeds arbitrary bytes to the label, calibration, camera (YAML, --intrinsics) and split parsers. The only acceptable
// outcomes are a parse or a monolss::Error; crashes, sanitizer reports and other exceptions are
// findings. The first byte picks the parser and the label format.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "monolss/core/calibration.h"
#include "monolss/core/camera.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_label.h"
#include "monolss/core/split.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (data[0] % 7) {
      case 0:
        monolss::ParseLabels(text, "fuzz", {monolss::LabelFormat::kGroundTruth, false});
        break;
      case 1:
        monolss::ParseLabels(text, "fuzz", {monolss::LabelFormat::kResult, false});
        break;
      case 2: {
        monolss::LabelReadStats stats;
        monolss::ParseLabels(text, "fuzz", {monolss::LabelFormat::kResult, true}, &stats);
        break;
      }
      case 3:
        monolss::ParseCalibration(text, "fuzz");
        break;
      case 4:
        monolss::ParseCameraYaml(std::string(text), "fuzz");
        break;
      case 5:
        monolss::ParseIntrinsics(std::string(text));
        break;
      default:
        monolss::ParseSplit(text, "fuzz");
        break;
    }
  } catch (const monolss::Error&) {
  }
  return 0;
}
