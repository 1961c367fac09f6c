// Internal (torch): RoIAlign (torchvision's legacy semantics, nn/detect/roi_align.h) as a
// differentiable LibTorch function, over the inference engine's forward and backward kernels.
#pragma once

#include <torch/torch.h>

namespace monolss::train {

// feature (B,C,H,W) float or double; boxes (N,5) [batch, x1, y1, x2, y2] in feature pixels
// (spatial scale 1). Returns (N,C,output,output). Differentiable with respect to `feature`.
torch::Tensor RoiAlign(const torch::Tensor& feature, const torch::Tensor& boxes, int output = 7);

}  // namespace monolss::train
