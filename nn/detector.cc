#include "nn/detector.h"

#include <mutex>

#include <torch/torch.h>

#include "core/error.h"
#include "nn/detect_net.h"
#include "nn/monolss_net.h"
#include "nn/preprocess.h"
#include "nn/state_dict.h"

namespace monolss {

std::string DetectorOptions::Validate() const {
  if (weights_path.empty()) return "no weights file given";
  if (num_threads < 0) return "num_threads must be >= 0";
  if (!(score_threshold >= 0 && score_threshold <= 1)) return "score_threshold must be in [0, 1]";
  if (top_k < 1 || top_k > 1000) return "top_k must be in 1..1000";
  for (const auto& size : class_mean_sizes) {
    for (double v : size) {
      if (!(v > 0 && v < 100)) return "class mean sizes must be positive metres";
    }
  }
  for (const std::string& name : class_names) {
    if (name.empty() || name.find_first_of(" \t\n") != std::string::npos) return "invalid class name";
  }
  if (input_width <= 0 || input_height <= 0 || input_width % 32 || input_height % 32) {
    return "the input size must be positive multiples of 32 (the official model: 1280x384)";
  }
  if (downsample != 4 || roi_size != 7) return "the MonoLSS network has downsample 4 and 7x7 RoIs";
  return "";
}

struct Detector::Impl {
  DetectorOptions options;
  nn::MonoLssNet net;
  std::mutex mutex;
};

Detector::Detector(const DetectorOptions& options) : impl_(std::make_unique<Impl>()) {
  if (const std::string problem = options.Validate(); !problem.empty()) {
    throw Error("detector options: " + problem);
  }
  impl_->options = options;
  if (options.num_threads > 0) torch::set_num_threads(options.num_threads);
  const TorchFile file = ReadTorchFile(options.weights_path);
  nn::LoadStateDict(*impl_->net, file, options.weights_path);
  impl_->net->eval();
  if (options.optimize) {
    impl_->net->FuseForInference();
    impl_->net->BuildInferenceGraph(1, options.input_height, options.input_width);  // one image
  }
}

Detector::~Detector() = default;

const DetectorOptions& Detector::options() const { return impl_->options; }

std::vector<Detection> Detector::Detect(const cv::Mat& image, const Calibration& calib) const {
  return DetectBatch({image}, {calib}).at(0);
}

std::vector<std::vector<Detection>> Detector::DetectBatch(
    const std::vector<cv::Mat>& images, const std::vector<Calibration>& calibs) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return nn::DetectWithNetwork(*impl_->net, impl_->options, images, calibs);
}

}  // namespace monolss
