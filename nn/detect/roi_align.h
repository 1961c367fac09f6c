// RoIAlign with torchvision's legacy semantics (aligned=False: no half-pixel shift, RoI width and
// height clamped to at least 1; adaptive sampling ratio ceil(size / bins); samples outside
// [-1, size] contribute 0), spatial scale 1, on raw arrays: the forward for inference, and the
// backward that training's autograd function wraps. Parallel over RoIs (forward) or channels
// (backward) with OpenMP, at the calling thread's OpenMP thread count.
#pragma once

#include <cstdint>

namespace monolss::detect {

struct FeatureShape {
  int64_t batch = 0, channels = 0, height = 0, width = 0;
};

// feature (B,C,H,W); boxes (N,5) [batch, x1, y1, x2, y2] in feature pixels; out (N,C,output,output).
template <typename T>
void RoiAlignForward(const T* feature, const FeatureShape& shape, const T* boxes, int64_t num_boxes,
                     int output, T* out);

// Adds d(sum(out * grad_out)) / d(feature) to grad_feature (B,C,H,W).
template <typename T>
void RoiAlignBackward(const T* grad_out, const FeatureShape& shape, const T* boxes, int64_t num_boxes,
                      int output, T* grad_feature);

}  // namespace monolss::detect
