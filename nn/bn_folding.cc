#include "nn/bn_folding.h"

namespace monolss::nn {

void FoldBatchNorm(torch::nn::Conv2dImpl& conv, const torch::nn::BatchNorm2dImpl& bn) {
  torch::NoGradGuard no_grad;
  // In double, so that the folded weights are the float32 values nearest the exact products.
  const auto f64 = [](const torch::Tensor& t) { return t.to(torch::kFloat64); };
  const torch::Tensor scale = f64(bn.weight) / torch::sqrt(f64(bn.running_var) + bn.options.eps());
  const torch::Tensor bias = conv.bias.defined() ? f64(conv.bias) : torch::zeros({conv.weight.size(0)}, torch::kFloat64);
  conv.weight.copy_(f64(conv.weight) * scale.view({-1, 1, 1, 1}));
  conv.bias = ((bias - f64(bn.running_mean)) * scale + f64(bn.bias)).to(conv.weight.dtype());
}

}  // namespace monolss::nn
