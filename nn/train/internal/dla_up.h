// Internal (torch): the DLAUp neck of the official code (GUPNet's variant with 3x3 projection
// and node convolutions and depthwise transposed-convolution upsampling), levels 2..5 to one
// 64-channel stride-4 feature. Module names equal the official keys under "feat_up.".
#pragma once

#include <vector>

#include <torch/torch.h>

namespace monolss::train {

// conv (no bias) + BN + ReLU, named conv/bn like the official Conv2d wrapper.
class ConvBnReluImpl : public torch::nn::Module {
 public:
  ConvBnReluImpl(int in_channels, int out_channels);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv{nullptr};
  torch::nn::BatchNorm2d bn{nullptr};
};
TORCH_MODULE(ConvBnRelu);

class IdaUpImpl : public torch::nn::Module {
 public:
  IdaUpImpl(const std::vector<int>& in_channels, const std::vector<int>& up_factors,
            int out_channels);
  // Fuses layers[i] into layers[i-1]'s resolution, left to right; returns the new layers.
  std::vector<torch::Tensor> forward(std::vector<torch::Tensor> layers);

 private:
  std::vector<ConvBnRelu> proj_, node_;
  std::vector<torch::nn::ConvTranspose2d> up_;
};
TORCH_MODULE(IdaUp);

class DlaUpImpl : public torch::nn::Module {
 public:
  DlaUpImpl();  // channels [64, 128, 256, 512], scales [1, 2, 4, 8]
  torch::Tensor forward(std::vector<torch::Tensor> levels2to5);

 private:
  std::vector<IdaUp> ida_;
};
TORCH_MODULE(DlaUp);

}  // namespace monolss::train
