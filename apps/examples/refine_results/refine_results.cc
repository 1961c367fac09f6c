// Refines the 3D boxes of a directory of KITTI result files (sidecars beside them are used when
// present) with the default refiner, one image at a time, and writes them to OUT_DIR.
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "monolss/core/calibration.h"
#include "monolss/core/detection.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/split.h"
#include "monolss/geometry/refiner.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s KITTI_ROOT SPLIT_FILE RESULT_DIR OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    const monolss::KittiRoot root(argv[1]);
    const monolss::ImageSizes sizes = monolss::ReadImageSizes(root.ImageSizesPath());
    std::vector<monolss::geometry::RefineInput> inputs;
    for (const std::string& id : monolss::ReadSplitFile(argv[2])) {
      monolss::geometry::RefineInput in;
      in.id = id;
      in.detections = monolss::ReadDetections(std::string(argv[3]) + "/" + id + ".txt");
      in.P2 = monolss::ReadCalibrationFile(root.CalibPath(id)).P2();
      std::tie(in.width, in.height) = monolss::FrameSize(&root, id, sizes, root.ImageSizesPath());
      inputs.push_back(std::move(in));
    }
    monolss::geometry::RefineOptions options;
    options.num_threads = 1;
    const monolss::geometry::Refiner refiner(options);
    const auto refined = refiner.RefineImages(inputs);
    std::filesystem::create_directories(argv[4]);
    for (size_t i = 0; i < inputs.size(); ++i) monolss::WriteDetections(argv[4], inputs[i].id, refined[i], 4);
    std::printf("refined %zu frames into %s\n", inputs.size(), argv[4]);
  } catch (const monolss::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
