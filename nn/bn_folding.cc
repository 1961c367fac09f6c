#include "nn/bn_folding.h"

namespace monolss::nn {

void FoldBatchNorm(torch::nn::Conv2dImpl& conv, const torch::nn::BatchNorm2dImpl& bn) {
  torch::NoGradGuard no_grad;
  const torch::Tensor scale = bn.weight / torch::sqrt(bn.running_var + bn.options.eps());
  const torch::Tensor bias =
      conv.bias.defined() ? conv.bias : torch::zeros({conv.weight.size(0)}, conv.weight.options());
  conv.weight.mul_(scale.view({-1, 1, 1, 1}));
  conv.bias = (bias - bn.running_mean) * scale + bn.bias;
}

}  // namespace monolss::nn
