// The detection pipeline under `monolss detect` and Python's monolss.detect_files: the frames
// (a KITTI split, one image, a folder or list of images, a video) with their cameras, the
// torch-free detector, the result set (OUT/<id>.txt and .json; for one's own frames also
// camera.txt and image_sizes.txt, apps/pipeline/own_frames.h) and the pictures.
#pragma once

#include <functional>
#include <string>

#include "monolss/core/image_io.h"
#include "monolss/nn/detect/detector.h"

namespace monolss::pipeline {

struct DetectionOptions {
  std::string weights;  // an official MonoLSS checkpoint (either torch.save format)
  // The frames: exactly one of a KITTI root with a split, one image, images (a folder or a
  // list file) or a video.
  std::string kitti_root, split;
  std::string part;  // training or testing; default testing for the split "test"
  std::string image, images, video;
  // The camera of image, images or video: exactly one of a KITTI calibration file, intrinsics
  // "fx,fy,cx,cy", or an OpenCV/ROS camera YAML (or KITTI calibration).
  std::string calib, intrinsics, camera;
  int64_t max_image_pixels = kMaxImagePixels;  // an image declaring more is refused from its header
  int every = 1;       // every N-th frame
  int max_frames = 0;  // at most this many (0: all)
  // A video frame that FFmpeg could not decode cleanly (seen where the program routes FFmpeg's
  // log, apps/video/video_io.h) ends the run with an error, the frames before it written, as a
  // truncated video does; lenient: it is detected on what FFmpeg made of it, and counted.
  bool lenient = false;

  double threshold = 0.2;  // heatmap score threshold
  int threads = 0;         // 0: one per core
  int batch = 1;           // images per network call, 1..64
  int input_width = 1280, input_height = 384;  // the network input (a model trained at another size)
  std::string convolutions = "auto";           // a name of detect::kConvolutionAlgorithmNames
  std::string winograd_isa = "avx512";         // a name of detect::kVectorIsaNames: the widest for our kernels
  std::string virtual_camera = "auto";         // auto, on or off (docs/cameras.md)
  double virtual_focal = detect::VirtualCameraOptions().focal;

  std::string out;  // the result set
  std::string viz;  // pictures: a folder (a PNG per frame) or a video file (.avi, .mp4, .mkv)
  bool overwrite = false;  // also into directories holding files this pipeline did not write

  // Throws Error for options that do not go together or are out of range.
  void Validate() const;
};

struct DetectionSummary {
  int frames = 0, detections = 0;
  int damaged_frames = 0;  // video frames FFmpeg could not decode cleanly (lenient)
};

// Validates, checks outputs against inputs, opens the frames (every check that needs no network:
// images, cameras, the video) before the weights load, detects and writes. A video that ends
// before its declared length throws Error after the frames before it are written. Throws Error.
// after_load runs once the detector has loaded (the program gives the memory freed while loading
// back to the system there: an allocator policy is the program's, not the library's).
DetectionSummary RunDetection(const DetectionOptions& options, const std::function<void()>& after_load = {});

}  // namespace monolss::pipeline
