#include "monolss/nn/detect/detector.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>

#include "monolss/core/error.h"
#include "monolss/nn/detect/decode.h"
#include "monolss/nn/detect/internal/network.h"
#include "monolss/nn/detect/internal/peaks.h"
#include "monolss/nn/detect/preprocess.h"
#include "monolss/nn/detect/internal/roi_stage.h"
#include "monolss/nn/detect/internal/thread_scope.h"
#include "monolss/nn/detect/memory_estimate.h"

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
  if (const std::string problem = virtual_camera.Validate(); !problem.empty()) return "virtual camera: " + problem;
  return "";
}

struct Detector::Impl {
  DetectorOptions options;
  std::unique_ptr<Network> network;
  std::mutex mutex;
  // The sample map of the last distorted camera (a video's frames share one).
  CameraView cached_view;
  cv::Mat cached_map;
};

Detector::Detector(const DetectorOptions& options) : impl_(std::make_unique<Impl>()) {
  if (const std::string problem = options.Validate(); !problem.empty()) {
    throw Error("detector options: " + problem);
  }
  if (const std::string problem = InputMemoryProblem(options.input_width, options.input_height); !problem.empty()) {
    throw Error("detector: " + problem);  // before the weights are read or any buffer allocated
  }
  impl_->options = options;
  const ThreadScope threads(options.num_threads);  // oneDNN fixes its thread count at creation
  impl_->network = std::make_unique<Network>(torchio::ReadTorchFile(options.weights_path), options.weights_path,
                                             options.input_height, options.input_width,
                                             GraphOptions{options.convolutions, options.winograd_isa});
}

Detector::~Detector() = default;

const DetectorOptions& Detector::options() const { return impl_->options; }

std::vector<Detection> Detector::Detect(const cv::Mat& image, const Camera& camera) const {
  return DetectBatch({image}, std::vector<Camera>{camera}).at(0);
}

std::vector<Detection> Detector::Detect(const cv::Mat& image, const Calibration& calib) const {
  return Detect(image, CameraFromCalibration(calib));
}

CameraView Detector::ViewFor(const Camera& camera, int image_width, int image_height) const {
  return MakeCameraView(camera, image_width, image_height, impl_->options.virtual_camera);
}

namespace {

// One image through the network: preprocessing, the dense graph, the peaks; the 2D-box heads
// and the RoI stage only for the peaks that reach the threshold (decoding drops the rest on the
// heatmap score alone), then decoding.
std::vector<Detection> DetectImage(Network& network, const DetectorOptions& o, const cv::Mat& image,
                                   const CameraView& view, const cv::Mat& sample_map) {
  const cv::Mat rgb = SwapRedBlue(image);
  const Preprocessed pre = PreprocessView(rgb, view, o.input_width, o.input_height, sample_map);
  ImageFrame frame;
  const ProjectionMatrix p2 = view.view.P2();
  for (int i = 0; i < 12; ++i) frame.p2[i] = static_cast<float>(p2(i / 4, i % 4));
  frame.coord_range = pre.coord_range;

  const DenseMaps& dense = network.Dense(pre.chw.data());
  std::vector<Peak> kept;
  std::vector<int64_t> cells;
  for (const Peak& p : TopKPeaks(dense.heatmap.data(), 3, dense.height, dense.width, o.top_k)) {
    if (p.score < o.score_threshold) continue;
    kept.push_back(p);
    cells.push_back(p.cell);
  }
  const std::vector<BoxAtPeak> boxes = network.box_heads().At(dense.feature.data(), dense.height, dense.width, cells);
  std::vector<RoiCandidate> candidates;
  for (size_t i = 0; i < kept.size(); ++i) {
    candidates.push_back({kept[i].cell, kept[i].cls, boxes[i].offset, boxes[i].size});
  }
  const RoiTensors rois = BuildRoiTensors(dense.feature.data(), dense.height, dense.width, candidates, frame);
  const std::vector<RoiHeadOutputs> heads =
      network.roi_heads().Run(rois.features.data(), static_cast<int64_t>(candidates.size()));

  std::vector<Detection> detections;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const RoiHeadOutputs& h = heads[i];
    std::array<float, kRoiCells> depth;
    for (int j = 0; j < kRoiCells; ++j) depth[j] = std::exp(-h.vis_depth_raw[j]) * rois.scale_depth[i];
    DetRowInputs in;
    in.cls = kept[i].cls;
    in.score = kept[i].score;
    in.x = kept[i].x;
    in.y = kept[i].y;
    in.offset_2d = candidates[i].offset_2d.data();
    in.size_2d = candidates[i].size_2d.data();
    in.heading = h.heading.data();
    in.size_3d = h.size_3d.data();
    in.offset_3d = h.offset_3d.data();
    in.depth = depth.data();
    in.depth_uncer = h.vis_depth_uncer.data();
    in.attention = h.attention.data();
    const std::optional<DecodedBox> box = DecodeDetRow(ExtractDetRow(in), frame.p2, pre.ratio_x, pre.ratio_y,
                                                       o.score_threshold, o.class_mean_sizes);
    if (box) {
      detections.push_back(ToDetection(*box, o.class_names[box->cls], depth.data(), h.vis_depth_uncer.data(),
                                       h.attention.data()));
      detections.back().object.box = view.BoxToUser(detections.back().object.box);
    }
  }
  return detections;
}

// Views with the same input sample map.
bool SameView(const CameraView& a, const CameraView& b) {
  const Camera &p = a.user, &q = b.user;
  return p.fx == q.fx && p.fy == q.fy && p.cx == q.cx && p.cy == q.cy && p.distortion == q.distortion &&
         a.is_virtual == b.is_virtual && a.view.fx == b.view.fx && a.view.cx == b.view.cx && a.view.cy == b.view.cy &&
         a.view_width == b.view_width && a.view_height == b.view_height;
}

}  // namespace

std::vector<std::vector<Detection>> Detector::DetectBatch(
    const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras) const {
  if (images.size() != cameras.size()) throw Error("DetectBatch: one camera per image");
  std::vector<CameraView> views;
  for (size_t b = 0; b < images.size(); ++b) {
    const cv::Mat& image = images[b];
    if (image.empty() || image.depth() != CV_8U || image.channels() != 3) {
      throw Error("Detect: expected an 8-bit 3-channel BGR image");
    }
    views.push_back(ViewFor(cameras[b], image.cols, image.rows));
  }
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const ThreadScope threads(impl_->options.num_threads);
  const DetectorOptions& o = impl_->options;
  std::vector<std::vector<Detection>> results;
  for (size_t b = 0; b < images.size(); ++b) {
    const CameraView& view = views[b];
    if (view.user.HasDistortion() && (impl_->cached_map.empty() || !SameView(view, impl_->cached_view))) {
      impl_->cached_map = InputSampleMap(view, o.input_width, o.input_height);
      impl_->cached_view = view;
    }
    const cv::Mat& map = view.user.HasDistortion() ? impl_->cached_map : cv::Mat();
    results.push_back(DetectImage(*impl_->network, o, images[b], view, map));
  }
  return results;
}

std::vector<std::vector<Detection>> Detector::DetectBatch(
    const std::vector<cv::Mat>& images, const std::vector<Calibration>& calibs) const {
  std::vector<Camera> cameras;
  for (const Calibration& calib : calibs) cameras.push_back(CameraFromCalibration(calib));
  return DetectBatch(images, cameras);
}

}  // namespace monolss::detect
