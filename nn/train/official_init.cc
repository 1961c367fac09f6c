#include "monolss/nn/train/internal/official_init.h"

#include <cmath>
#include <string>

namespace monolss::train {
namespace {

bool StartsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// fill_up_weights: a bilinear kernel in channel 0, copied to every (grouped) channel.
void FillUpWeights(torch::Tensor& w) {
  const int64_t k = w.size(2);
  const double f = std::ceil(k / 2.0), c = (2 * f - 1 - static_cast<int64_t>(f) % 2) / (2.0 * f);
  auto kernel = torch::empty({k, k});
  for (int64_t i = 0; i < k; ++i)
    for (int64_t j = 0; j < k; ++j)
      kernel[i][j] = (1 - std::fabs(i / f - c)) * (1 - std::fabs(j / f - c));
  w.copy_(kernel.expand_as(w));
}

}  // namespace

void InitializeLikeOfficial(MonoLssNetImpl& net) {
  torch::NoGradGuard no_grad;
  for (const auto& item : net.named_modules()) {
    const std::string& name = item.key();
    torch::nn::Module* m = item.value().get();
    const bool dense = StartsWith(name, "backbone") || StartsWith(name, "feat_up");
    const bool head_2d = StartsWith(name, "offset_2d") || StartsWith(name, "size_2d");
    const bool head_3d = !dense && !head_2d && !StartsWith(name, "heatmap");
    if (auto* conv = dynamic_cast<torch::nn::Conv2dImpl*>(m)) {
      torch::Tensor& w = conv->weight;
      if (dense) {
        const double n = static_cast<double>(w.size(2) * w.size(3) * w.size(0));
        w.normal_(0, std::sqrt(2.0 / n));
      } else if (head_2d) {
        w.normal_(0, 0.001);
        if (conv->bias.defined()) conv->bias.zero_();
      } else if (head_3d) {
        torch::nn::init::xavier_uniform_(w);
        if (conv->bias.defined()) conv->bias.zero_();
      }
    } else if (auto* up = dynamic_cast<torch::nn::ConvTranspose2dImpl*>(m)) {
      FillUpWeights(up->weight);
    } else if (auto* bn = dynamic_cast<torch::nn::BatchNorm2dImpl*>(m)) {
      bn->weight.fill_(1);
      bn->bias.zero_();
    }
  }
  // The last heatmap convolution starts at a prior of sigmoid(-2.19) ~ 0.1.
  for (auto& p : net.named_parameters()) {
    if (p.key() == "heatmap.2.bias") p.value().fill_(-2.19);
  }
}

}  // namespace monolss::train
