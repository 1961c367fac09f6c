// The official decoding of one detection (lib/helpers/decode_helper.py, in its float32/float64
// order): the 37 values extract_dets_from_outputs gathers per peak, and decode_detections'
// KITTI box. Shared by the inference engine and training's in-process evaluation.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "monolss/core/detection.h"

namespace monolss::detect {

// [cls, score, x, y, w, h (feature px), heading 24, size_3d residual 3, x3d, y3d, depth at the
// attention argmax, confidence sum(p^2)/sum(p) with p = exp(-exp(u/2))].
using DetRow = std::array<float, 37>;

struct DetRowInputs {
  int cls = 0;
  float score = 0, x = 0, y = 0;  // the peak and its cell
  const float* offset_2d = nullptr;  // 2
  const float* size_2d = nullptr;    // 2
  const float* heading = nullptr;    // 24
  const float* size_3d = nullptr;    // 3
  const float* offset_3d = nullptr;  // 2
  const float* depth = nullptr;      // 49: exp(-raw) * scale_depth
  const float* depth_uncer = nullptr;  // 49: log-variance
  const float* attention = nullptr;  // 49: LSS logits
};
DetRow ExtractDetRow(const DetRowInputs& in);

// The index of the largest of the 49 attention logits (the first on ties).
int AttentionArgmax(const float* attention);

struct DecodedBox {
  int cls = 0;
  double alpha = 0, x1 = 0, y1 = 0, x2 = 0, y2 = 0, h = 0, w = 0, l = 0, x = 0, y = 0, z = 0,
         ry = 0, score = 0;
};

// decode_detections for one row: nothing when the heatmap score is below `threshold`, the class
// is not 0..2, or a size is negative. `p2`: the image's P2 (3x4 row-major, float32 as the
// official Calibration holds it); ratio: image size / output grid size; mean_sizes: [h, w, l]
// per class (Pedestrian, Car, Cyclist), added to the size residuals.
std::optional<DecodedBox> DecodeDetRow(const DetRow& row, const std::array<float, 12>& p2, double ratio_x,
                                       double ratio_y, double threshold,
                                       const std::array<std::array<double, 3>, 3>& mean_sizes);

// The detection of a decoded box: its KITTI result object (truncation and occlusion 0, as the
// official tester writes them) and its 49 samples: `depth` (exp(-raw) * scale_depth), sigmas
// exp(u/2) of `depth_uncer`, selection probabilities softmax(`attention`); depth_sigma is the
// sigma of the sample the attention picks (that of box.z).
Detection ToDetection(const DecodedBox& box, const std::string& type, const float* depth,
                      const float* depth_uncer, const float* attention);

}  // namespace monolss::detect
