// MonoLSS on one image: loads an official checkpoint (no LibTorch), detects, and writes the KITTI
// result file and its sidecar (depth sigma, the 49 samples) into OUT_DIR, named after the image.
// CAMERA: a KITTI calibration, or an OpenCV/ROS camera YAML (its lens distortion is removed; a
// focal length other than KITTI's is handled by the detector's virtual camera).
#include <cstdio>
#include <filesystem>

#include "monolss/core/camera.h"
#include "monolss/core/detection.h"
#include "monolss/core/error.h"
#include "monolss/core/image_io.h"
#include "monolss/nn/detect/detector.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s CHECKPOINT IMAGE CAMERA OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    monolss::detect::DetectorOptions options;
    options.weights_path = argv[1];
    options.num_threads = 2;
    const monolss::detect::Detector detector(options);
    const std::vector<monolss::Detection> detections =
        detector.Detect(monolss::ReadImage(argv[2]), monolss::ReadCameraFile(argv[3]));
    std::filesystem::create_directories(argv[4]);
    monolss::WriteDetections(argv[4], std::filesystem::path(argv[2]).stem().string(), detections);
    for (const monolss::Detection& d : detections) {
      std::printf("%s score %.3f at z = %.2f m (sigma %.2f)\n", d.object.type.c_str(), *d.object.score,
                  d.depth, d.depth_sigma);
    }
  } catch (const monolss::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
