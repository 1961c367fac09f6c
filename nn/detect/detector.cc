#include "nn/detect/detector.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "nn/detect/decode.h"
#include "nn/detect/internal/network.h"
#include "nn/detect/internal/peaks.h"
#include "nn/detect/preprocess.h"
#include "nn/detect/internal/roi_stage.h"
#include "nn/detect/internal/thread_scope.h"

namespace monolss::detect {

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
  std::unique_ptr<Network> network;
  std::mutex mutex;
};

Detector::Detector(const DetectorOptions& options) : impl_(std::make_unique<Impl>()) {
  if (const std::string problem = options.Validate(); !problem.empty()) {
    throw Error("detector options: " + problem);
  }
  impl_->options = options;
  const ThreadScope threads(options.num_threads);  // oneDNN fixes its thread count at creation
  const torchio::TorchFile file = torchio::ReadTorchFile(options.weights_path);
  impl_->network = std::make_unique<Network>(file, options.weights_path, 1, options.input_height,
                                             options.input_width, options.winograd);
}

Detector::~Detector() = default;

const DetectorOptions& Detector::options() const { return impl_->options; }

std::vector<Detection> Detector::Detect(const cv::Mat& image, const Calibration& calib) const {
  return DetectBatch({image}, {calib}).at(0);
}

namespace {

// The detection of one decoded box with its 49 samples.
Detection MakeDetection(const DecodedBox& box, const RoiHeadOutputs& heads, float scale_depth,
                        const DetectorOptions& o) {
  Detection d;
  d.object = ToKittiObject(box, o.class_names[box.cls]);
  DepthSamples s;
  const float max_logit = *std::max_element(heads.attention.begin(), heads.attention.end());
  float sum = 0;
  std::array<float, kRoiCells> e;
  for (int i = 0; i < kRoiCells; ++i) sum += e[i] = std::exp(heads.attention[i] - max_logit);
  for (int i = 0; i < kRoiCells; ++i) {
    s.depth[i] = std::exp(-heads.vis_depth_raw[i]) * scale_depth;
    s.sigma[i] = std::exp(0.5f * heads.vis_depth_uncer[i]);
    s.selection[i] = e[i] / sum;
  }
  d.depth = box.z;
  d.depth_sigma = s.sigma[AttentionArgmax(heads.attention.data())];
  d.samples = s;
  return d;
}

}  // namespace

std::vector<std::vector<Detection>> Detector::DetectBatch(
    const std::vector<cv::Mat>& images, const std::vector<Calibration>& calibs) const {
  if (images.size() != calibs.size()) throw Error("DetectBatch: one calibration per image");
  if (images.empty()) return {};
  const DetectorOptions& o = impl_->options;
  const int64_t batch = static_cast<int64_t>(images.size());
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const ThreadScope threads(o.num_threads);

  const int64_t image_floats = 3 * int64_t{o.input_height} * o.input_width;
  std::vector<float> input(batch * image_floats);
  std::vector<Preprocessed> pre(batch);
  std::vector<ImageFrame> frames(batch);
  for (int64_t b = 0; b < batch; ++b) {
    if (images[b].empty() || images[b].depth() != CV_8U || images[b].channels() != 3) {
      throw Error("Detect: expected an 8-bit 3-channel BGR image");
    }
    cv::Mat rgb;
    cv::cvtColor(images[b], rgb, cv::COLOR_BGR2RGB);
    pre[b] = PreprocessForTest(rgb, o.input_width, o.input_height);
    std::memcpy(input.data() + b * image_floats, pre[b].chw.data(), image_floats * sizeof(float));
    for (int i = 0; i < 12; ++i) frames[b].p2[i] = static_cast<float>(calibs[b].P2()(i / 4, i % 4));
    frames[b].coord_range = pre[b].coord_range;
  }

  const DenseMaps dense = impl_->network->Dense(input.data(), batch, o.input_height, o.input_width);
  const int64_t plane = dense.height * dense.width;
  // Only peaks that reach the threshold can become detections (decoding drops the rest on the
  // heatmap score alone): the 2D-box heads and the RoI stage run on those.
  std::vector<Peak> kept;
  std::vector<RoiCandidate> candidates;
  for (int64_t b = 0; b < batch; ++b) {
    std::vector<int64_t> cells;
    const size_t first = kept.size();
    for (const Peak& p : TopKPeaks(dense.heatmap.data() + b * 3 * plane, 3, dense.height, dense.width, o.top_k)) {
      if (p.score < o.score_threshold) continue;
      kept.push_back(p);
      cells.push_back(p.cell);
    }
    const std::vector<BoxAtPeak> boxes =
        impl_->network->box_heads().At(dense.feature.data() + b * 64 * plane, dense.height, dense.width, cells);
    for (size_t i = 0; i < boxes.size(); ++i) {
      const Peak& p = kept[first + i];
      candidates.push_back({b, p.cell, p.cls, boxes[i].offset, boxes[i].size});
    }
  }
  const FeatureShape shape{batch, 64, dense.height, dense.width};
  const RoiTensors rois = BuildRoiTensors(dense.feature.data(), shape, candidates, frames);
  const std::vector<RoiHeadOutputs> heads =
      impl_->network->roi_heads().Run(rois.features.data(), static_cast<int64_t>(candidates.size()));

  std::vector<std::vector<Detection>> results(batch);
  for (size_t i = 0; i < candidates.size(); ++i) {
    const RoiCandidate& c = candidates[i];
    const RoiHeadOutputs& h = heads[i];
    std::array<float, kRoiCells> depth;
    for (int j = 0; j < kRoiCells; ++j) depth[j] = std::exp(-h.vis_depth_raw[j]) * rois.scale_depth[i];
    DetRowInputs in;
    in.cls = c.cls;
    in.score = kept[i].score;
    in.x = kept[i].x;
    in.y = kept[i].y;
    in.offset_2d = c.offset_2d.data();
    in.size_2d = c.size_2d.data();
    in.heading = h.heading.data();
    in.size_3d = h.size_3d.data();
    in.offset_3d = h.offset_3d.data();
    in.depth = depth.data();
    in.depth_uncer = h.vis_depth_uncer.data();
    in.attention = h.attention.data();
    const std::optional<DecodedBox> box =
        DecodeDetRow(ExtractDetRow(in), frames[c.batch].p2, pre[c.batch].ratio_x, pre[c.batch].ratio_y,
                     o.score_threshold, o.class_mean_sizes);
    if (box) results[c.batch].push_back(MakeDetection(*box, h, rois.scale_depth[i], o));
  }
  return results;
}

}  // namespace monolss::detect
