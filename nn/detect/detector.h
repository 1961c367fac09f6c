// monolss::detect::Detector: MonoLSS monocular 3D detection on CPU. An image and its camera in,
// 3D boxes with depth uncertainties out. Needs no LibTorch: the network runs on oneDNN from the
// checkpoint's tensors (docs/detection.md), and this header includes neither.
//
// Thread safety: a Detector may be shared between threads; calls to Detect and DetectBatch are
// serialised internally (each call already uses `num_threads` cores), so for throughput give
// DetectBatch several images at once or use one Detector per thread. Each Detector runs its
// work on `num_threads` OpenMP threads of the calling thread; the caller's own OpenMP setting is
// restored when a call returns, and nothing process-wide changes.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "monolss/core/calibration.h"
#include "monolss/core/camera.h"
#include "monolss/core/detection.h"
#include "monolss/nn/detect/camera_view.h"
#include "monolss/nn/detect/convolution_algorithm.h"

namespace monolss::detect {

struct DetectorOptions {
  std::string weights_path;  // an official checkpoint (torch.save, zip or legacy format)
  int num_threads = 0;       // 0: the calling thread's OpenMP default (one per core)
  // Decoding, as the official tester: a detection is kept when its heatmap score (before the
  // depth confidence is multiplied in) reaches the threshold. Only those peaks run the RoI stage.
  double score_threshold = 0.2;
  int top_k = 50;
  // How the convolutions run (convolution_algorithm.h). The detections agree to
  // float rounding whichever runs.
  ConvolutionAlgorithm convolutions = ConvolutionAlgorithm::kAuto;
  VectorIsa winograd_isa = VectorIsa::kAvx512;  // the widest the engine's own kernels may use
  // The official model's fixed configuration; Validate() rejects anything else.
  int input_width = 1280, input_height = 384, downsample = 4, roi_size = 7;
  std::array<std::string, 3> class_names = {"Pedestrian", "Car", "Cyclist"};
  // Mean [h, w, l] per class, added to the predicted size residuals (lib/datasets/kitti.py).
  std::array<std::array<double, 3>, 3> class_mean_sizes = {{{1.76255119, 0.66068622, 0.84422524},
                                                            {1.52563191462, 1.62856739989, 3.88311640418},
                                                            {1.73698127, 0.59706367, 1.76282397}}};

  // How images of other cameras are seen (camera_view.h): by default through a virtual camera
  // with KITTI's focal when theirs differs; KITTI's own cameras take the official path.
  VirtualCameraOptions virtual_camera;

  std::string Validate() const;  // empty when valid
};

class Detector {
 public:
  // Loads the weights and builds the network for one image of the input size (the checkpoint's
  // tensors then live on only in the layouts the network reads); throws
  // monolss::Error for invalid options, an unreadable or corrupt file, or weights that do not
  // fit the network (naming the missing/unexpected/mis-shaped tensors).
  explicit Detector(const DetectorOptions& options);
  ~Detector();
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;

  // `image`: 8-bit BGR (as cv::imread gives) of any size; `camera`: its intrinsics (and lens
  // distortion, removed in the preprocessing), valid for the image's size (Camera::Problem;
  // monolss::Error otherwise). 2D boxes are in the image's undistorted pixels, 3D boxes in the
  // camera's frame, whether or not a virtual camera was used. Each detection carries the 49 per-sample depths, sigmas (exp(u/2)) and LSS selection
  // probabilities (softmax of the attention logits); `depth` is the sample with the largest
  // attention logit, as the official decoder picks it, and `depth_sigma` its sigma.
  std::vector<Detection> Detect(const cv::Mat& image, const Camera& camera) const;
  // A KITTI calibration's P2 as the camera.
  std::vector<Detection> Detect(const cv::Mat& image, const Calibration& calib) const;
  // The images one after another (the network's graph is built once, for one image).
  std::vector<std::vector<Detection>> DetectBatch(const std::vector<cv::Mat>& images,
                                                  const std::vector<Camera>& cameras) const;
  std::vector<std::vector<Detection>> DetectBatch(const std::vector<cv::Mat>& images,
                                                  const std::vector<Calibration>& calibs) const;
  // How an image of that camera and size is seen (virtual or not); throws like Detect.
  CameraView ViewFor(const Camera& camera, int image_width, int image_height) const;

  const DetectorOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace monolss::detect
