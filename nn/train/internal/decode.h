// Internal (torch): the official path around the LibTorch network, for training and its
// in-process evaluation: heatmap peaks (sigmoid, clamp, 3x3 max-pool NMS, top-K per class then
// overall), the RoI tensor of each peak (differentiable), and the rows of
// extract_dets_from_outputs; decoding them into boxes is nn/detect/decode.h's, shared with the
// inference engine.
#pragma once

#include <array>
#include <vector>

#include <torch/torch.h>

#include "monolss/nn/detect/decode.h"
#include "monolss/nn/train/internal/monolss_net.h"

namespace monolss::train {

struct Peaks {
  torch::Tensor scores;          // (B,K) sigmoid heatmap after NMS
  torch::Tensor inds;            // (B,K) int64: y * W + x
  torch::Tensor cls_ids;         // (B,K) int32: 0 Pedestrian, 1 Car, 2 Cyclist
  torch::Tensor xs, ys;          // (B,K) float cell coordinates
};
Peaks TopKPeaks(const torch::Tensor& heatmap_logits, int k);

// Values of a (B,C,H,W) map at flat cell indices (B,K): (B,K,C).
torch::Tensor GatherAtCells(const torch::Tensor& map, const torch::Tensor& inds);

// The 2D-box head outputs at the peaks, (B,K,2) each, read from the dense maps.
struct BoxesAtPeaks {
  torch::Tensor offset, size;
};
BoxesAtPeaks BoxHeadsAt(const DenseOutputs& dense, const torch::Tensor& inds);

struct RoiOutputs {
  torch::Tensor boxes;        // (N,5) [batch, x1, y1, x2, y2] feature pixels
  torch::Tensor feature;      // (N,69,7,7)
  RoiHeadOutputs heads;
  torch::Tensor scale_depth;  // (N,)
  torch::Tensor vis_depth;    // (N,7,7) exp(-raw) * scale_depth
};

// calibs (B,3,4) P2, coord_ranges (B,2,2) [[x0,y0],[x1,y1]] of the input crop in the image.
// inds and cls_ids (B,K), `boxes` the 2D-head outputs at those cells; `mask` (B,K), when given,
// keeps only the set slots, in (b, k) order (training: the ground-truth cells with mask_2d).
RoiOutputs RoiStage(MonoLssNetImpl& net, const torch::Tensor& feature, const BoxesAtPeaks& boxes,
                    const torch::Tensor& inds, const torch::Tensor& cls_ids,
                    const torch::Tensor& calibs, const torch::Tensor& coord_ranges,
                    const torch::Tensor& mask = {});

// extract_dets_from_outputs: (B,K,37) [cls, score, x, y, w, h, heading 24, size 3, x3d, y3d,
// depth at the attention argmax, confidence sum(p^2)/sum(p) with p = exp(-exp(u/2))].
torch::Tensor ExtractDets(const Peaks& peaks, const BoxesAtPeaks& boxes, const RoiOutputs& rois, int k);

// decode_detections for one image's (K,37) rows (see detect::DecodeDetRow); `p2` (3,4).
// Each box with the row it came from.
std::vector<std::pair<int, detect::DecodedBox>> DecodeDetections(
    const torch::Tensor& dets_one_image, const torch::Tensor& p2, double ratio_x, double ratio_y,
    double threshold, const std::array<std::array<double, 3>, 3>& mean_sizes);

}  // namespace monolss::train
