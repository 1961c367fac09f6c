#include "monolss/nn/train/internal/lss.h"

namespace monolss::train {

torch::Tensor LssMask(const torch::Tensor& logits, const LssOptions& o, const torch::Tensor& exponential) {
  const torch::Tensor e = exponential.defined() ? exponential : torch::empty_like(logits).exponential_();
  const torch::Tensor y_soft = ((logits + (-e.log())) / o.tau).softmax(-1);
  torch::Tensor y_hard;
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor sorted = std::get<0>(torch::sort(y_soft, -1));
    const torch::Tensor ratios = sorted.slice(1, 1) / sorted.slice(1, 0, -1);
    auto [max_ratio, at] = torch::max(ratios, -1);
    const torch::Tensor lower = sorted.gather(1, at.view({-1, 1}));
    const torch::Tensor divided = (max_ratio > o.ratio_threshold).view({-1, 1});
    if (o.variant == LssVariant::kOfficial) {
      const torch::Tensor threshold = torch::where(divided, lower, torch::zeros_like(lower));
      y_hard = torch::where(y_soft >= threshold, y_soft, torch::zeros_like(y_soft));
    } else {
      const torch::Tensor keep = torch::logical_or(y_soft > lower, divided.logical_not());
      y_hard = keep.to(y_soft.dtype());
    }
  }
  return (y_hard - y_soft).detach() + y_soft;
}

}  // namespace monolss::train
