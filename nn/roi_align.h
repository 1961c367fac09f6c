// Internal (torch): RoIAlign with torchvision's legacy semantics (aligned=False: no half-pixel
// shift, RoI width and height clamped to at least 1; adaptive sampling ratio ceil(size / bins);
// samples outside [-1, size] contribute 0), on CPU in parallel, with forward and backward.
#pragma once

#include <torch/torch.h>

namespace monolss::nn {

// feature (B,C,H,W) float or double; boxes (N,5) [batch, x1, y1, x2, y2] in feature pixels
// (spatial scale 1). Returns (N,C,output,output). Differentiable with respect to `feature`.
torch::Tensor RoiAlign(const torch::Tensor& feature, const torch::Tensor& boxes, int output = 7);

}  // namespace monolss::nn
