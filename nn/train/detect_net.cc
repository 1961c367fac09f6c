#include "monolss/nn/train/internal/detect_net.h"

#include <cstring>

#include <opencv2/imgproc.hpp>

#include "monolss/core/error.h"
#include "monolss/nn/detect/preprocess.h"
#include "monolss/nn/train/internal/decode.h"

namespace monolss::train {

std::vector<std::vector<Detection>> DetectWithNetwork(MonoLssNetImpl& net, const detect::DetectorOptions& o,
                                                     const std::vector<cv::Mat>& images,
                                                     const std::vector<Calibration>& calibs) {
  if (images.size() != calibs.size()) throw Error("DetectBatch: one calibration per image");
  if (images.empty()) return {};
  const int64_t batch = static_cast<int64_t>(images.size());
  const int k = o.top_k;

  torch::Tensor input = torch::empty({batch, 3, o.input_height, o.input_width});
  torch::Tensor calib_t = torch::empty({batch, 3, 4});
  torch::Tensor ranges = torch::empty({batch, 2, 2});
  std::vector<detect::Preprocessed> pre(batch);
  for (int64_t b = 0; b < batch; ++b) {
    if (images[b].empty() || images[b].depth() != CV_8U || images[b].channels() != 3) {
      throw Error("Detect: expected an 8-bit 3-channel BGR image");
    }
    cv::Mat rgb;
    cv::cvtColor(images[b], rgb, cv::COLOR_BGR2RGB);
    pre[b] = detect::PreprocessForTest(rgb, o.input_width, o.input_height);
    std::memcpy(input[b].data_ptr<float>(), pre[b].chw.data(), pre[b].chw.size() * sizeof(float));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) calib_t[b][r][c] = static_cast<float>(calibs[b].P2()(r, c));
    const auto& cr = pre[b].coord_range;
    ranges[b] = torch::tensor({{cr[0], cr[1]}, {cr[2], cr[3]}});
  }

  torch::NoGradGuard no_grad;
  const DenseOutputs dense = net.ForwardDense(input);
  const Peaks peaks = TopKPeaks(dense.heatmap_logits, k);
  const BoxesAtPeaks boxes = BoxHeadsAt(dense, peaks.inds);
  const RoiOutputs rois = RoiStage(net, dense.feature, boxes, peaks.inds, peaks.cls_ids, calib_t, ranges);
  const torch::Tensor dets = ExtractDets(peaks, boxes, rois, k);
  const torch::Tensor depth = rois.vis_depth.reshape({batch * k, 49}).contiguous();
  const torch::Tensor uncer = rois.heads.vis_depth_uncer.reshape({batch * k, 49}).contiguous();
  const torch::Tensor logits = rois.heads.attention.reshape({batch * k, 49}).contiguous();
  std::vector<std::vector<Detection>> results(batch);
  for (int64_t b = 0; b < batch; ++b) {
    for (const auto& [roi, box] : DecodeDetections(dets[b], calib_t[b], pre[b].ratio_x, pre[b].ratio_y,
                                                   o.score_threshold, o.class_mean_sizes)) {
      const int64_t row = (b * k + roi) * 49;
      results[b].push_back(detect::ToDetection(box, o.class_names[box.cls], depth.data_ptr<float>() + row,
                                               uncer.data_ptr<float>() + row, logits.data_ptr<float>() + row));
    }
  }
  return results;
}

}  // namespace monolss::train
