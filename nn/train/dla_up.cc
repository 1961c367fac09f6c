#include "monolss/nn/train/internal/dla_up.h"

namespace monolss::train {

namespace tnn = torch::nn;

ConvBnReluImpl::ConvBnReluImpl(int in_channels, int out_channels) {
  conv = register_module(
      "conv", tnn::Conv2d(tnn::Conv2dOptions(in_channels, out_channels, 3).padding(1).bias(false)));
  bn = register_module("bn", tnn::BatchNorm2d(out_channels));
}

torch::Tensor ConvBnReluImpl::forward(const torch::Tensor& x) {
  return bn(conv(x)).relu_();
}




IdaUpImpl::IdaUpImpl(const std::vector<int>& in_channels, const std::vector<int>& up_factors,
                     int out_channels) {
  for (size_t i = 1; i < in_channels.size(); ++i) {
    const std::string n = std::to_string(i);
    const int f = up_factors[i];
    proj_.push_back(register_module("proj_" + n, ConvBnRelu(in_channels[i], out_channels)));
    up_.push_back(register_module(
        "up_" + n, tnn::ConvTranspose2d(tnn::ConvTranspose2dOptions(out_channels, out_channels, f * 2)
                                            .stride(f)
                                            .padding(f / 2)
                                            .groups(out_channels)
                                            .bias(false))));
    node_.push_back(register_module("node_" + n, ConvBnRelu(2 * out_channels, out_channels)));
  }
}

std::vector<torch::Tensor> IdaUpImpl::forward(std::vector<torch::Tensor> layers) {
  for (size_t i = 1; i < layers.size(); ++i) {
    const torch::Tensor projected = proj_[i - 1](layers[i]);
    const torch::Tensor up = up_[i - 1](projected);
    layers[i] = node_[i - 1](torch::cat({layers[i - 1], up}, 1));
  }
  return layers;
}

DlaUpImpl::DlaUpImpl() {
  std::vector<int> channels = {64, 128, 256, 512}, scales = {1, 2, 4, 8};
  const int n = static_cast<int>(channels.size());
  for (int i = 0; i < n - 1; ++i) {
    const int j = n - i - 2;  // the official negative index -i-2
    std::vector<int> in(channels.begin() + j, channels.end()), factors;
    for (int k = j; k < n; ++k) factors.push_back(scales[k] / scales[j]);
    ida_.push_back(register_module("ida_" + std::to_string(i), IdaUp(in, factors, channels[j])));
    for (int k = j + 1; k < n; ++k) {
      scales[k] = scales[j];
      channels[k] = channels[j];
    }
  }
}

torch::Tensor DlaUpImpl::forward(std::vector<torch::Tensor> layers) {
  const int n = static_cast<int>(layers.size());
  for (int i = 0; i < n - 1; ++i) {
    std::vector<torch::Tensor> tail(layers.begin() + (n - i - 2), layers.end());
    tail = ida_[i](tail);
    std::copy(tail.begin(), tail.end(), layers.begin() + (n - i - 2));
  }
  return layers.back();
}

}  // namespace monolss::train
