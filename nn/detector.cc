#include "nn/detector.h"

#include <cmath>
#include <mutex>

#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include "core/error.h"
#include "nn/decode.h"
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
  if (input_width != 1280 || input_height != 384 || downsample != 4 || roi_size != 7) {
    return "the official MonoLSS model needs a 1280x384 input, downsample 4 and 7x7 RoIs";
  }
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
  if (options.optimize) impl_->net->FuseForInference();
}

Detector::~Detector() = default;

const DetectorOptions& Detector::options() const { return impl_->options; }

std::vector<Detection> Detector::Detect(const cv::Mat& image, const Calibration& calib) const {
  return DetectBatch({image}, {calib}).at(0);
}

std::vector<std::vector<Detection>> Detector::DetectBatch(
    const std::vector<cv::Mat>& images, const std::vector<Calibration>& calibs) const {
  if (images.size() != calibs.size()) throw Error("DetectBatch: one calibration per image");
  if (images.empty()) return {};
  const DetectorOptions& o = impl_->options;
  const int64_t batch = static_cast<int64_t>(images.size());
  const int k = o.top_k;

  torch::Tensor input = torch::empty({batch, 3, o.input_height, o.input_width});
  torch::Tensor calib_t = torch::empty({batch, 3, 4});
  torch::Tensor ranges = torch::empty({batch, 2, 2});
  std::vector<nn::Preprocessed> pre(batch);
  for (int64_t b = 0; b < batch; ++b) {
    if (images[b].empty() || images[b].depth() != CV_8U || images[b].channels() != 3) {
      throw Error("Detect: expected an 8-bit 3-channel BGR image");
    }
    cv::Mat rgb;
    cv::cvtColor(images[b], rgb, cv::COLOR_BGR2RGB);
    pre[b] = nn::PreprocessForTest(rgb);
    std::memcpy(input[b].data_ptr<float>(), pre[b].chw.data(), pre[b].chw.size() * sizeof(float));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) calib_t[b][r][c] = static_cast<float>(calibs[b].P2()(r, c));
    const auto& cr = pre[b].coord_range;
    ranges[b] = torch::tensor({{cr[0], cr[1]}, {cr[2], cr[3]}});
  }

  std::lock_guard<std::mutex> lock(impl_->mutex);
  torch::NoGradGuard no_grad;
  nn::MonoLssNetImpl& net = *impl_->net;
  const nn::DenseOutputs dense = net.ForwardDense(input);
  const nn::Peaks peaks = nn::TopKPeaks(dense.heatmap_logits, k);
  const nn::RoiOutputs rois = nn::RoiStage(net, dense.feature, dense.offset_2d, dense.size_2d,
                                           peaks.inds, peaks.cls_ids, calib_t, ranges);
  const torch::Tensor dets = nn::ExtractDets(peaks, dense.offset_2d, dense.size_2d, rois, k);
  const torch::Tensor depth = rois.vis_depth.reshape({batch * k, 49}).contiguous();
  const torch::Tensor sigma = (0.5 * rois.heads.vis_depth_uncer).exp().reshape({batch * k, 49}).contiguous();
  const torch::Tensor logits = rois.heads.attention.reshape({batch * k, 49});
  const torch::Tensor selection = torch::softmax(logits, 1).contiguous();
  const torch::Tensor picked = logits.argmax(1).contiguous();

  const auto depth_a = depth.accessor<float, 2>(), sigma_a = sigma.accessor<float, 2>();
  const auto selection_a = selection.accessor<float, 2>();
  const auto picked_a = picked.accessor<int64_t, 1>();
  std::vector<std::vector<Detection>> results(batch);
  for (int64_t b = 0; b < batch; ++b) {
    for (const nn::DecodedBox& box : nn::DecodeDetections(
             dets[b], calib_t[b], pre[b].ratio_x, pre[b].ratio_y, o.score_threshold,
             o.class_mean_sizes)) {
      Detection d;
      KittiObject& obj = d.object;
      obj.type = o.class_names[box.cls];
      obj.truncated = 0;
      obj.occluded = 0;
      obj.alpha = box.alpha;
      obj.box = Box2D{box.x1, box.y1, box.x2, box.y2};
      obj.box3d = Box3D{box.h, box.w, box.l, box.x, box.y, box.z, box.ry};
      obj.score = box.score;
      const int64_t row = b * k + box.roi;
      DepthSamples s;
      for (int i = 0; i < 49; ++i) {
        s.depth[i] = depth_a[row][i];
        s.sigma[i] = sigma_a[row][i];
        s.selection[i] = selection_a[row][i];
      }
      const int64_t best = picked_a[row];
      d.depth = box.z;
      d.depth_sigma = s.sigma[best];
      d.samples = s;
      results[b].push_back(std::move(d));
    }
  }
  return results;
}

}  // namespace monolss
