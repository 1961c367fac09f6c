// Internal (torch): folding an eval-mode BatchNorm into the convolution before it, for fast
// inference: W' = W * g / sqrt(v + eps), b' = (b - m) * g / sqrt(v + eps) + beta.
#pragma once

#include <torch/torch.h>

namespace monolss::nn {

void FoldBatchNorm(torch::nn::Conv2dImpl& conv, const torch::nn::BatchNorm2dImpl& bn);

}  // namespace monolss::nn
