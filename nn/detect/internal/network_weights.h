// Internal: the MonoLSS weights for inference, taken from a checkpoint's state_dict by the
// official names, each BatchNorm folded into the convolution before it (in double, so that the
// folded weights are the float32 values nearest the exact products).
//
// The network's builders ask for every layer once, by name and expected shape. A storage of the
// file is released as soon as the last tensor in it has been taken, so that the checkpoint and
// the network are not both held in memory. Missing, mis-shaped and never-asked-for tensors are
// collected and reported together by Check().
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "monolss/nn/torchio/state_dict.h"

namespace monolss::detect {

// A 2D convolution ready for inference: OIHW weights, a bias (zeros where the layer has none).
struct ConvLayer {
  int64_t out_channels = 0, in_channels = 0, kernel = 1, stride = 1, padding = 0;
  std::vector<float> weight;  // out x in x kernel x kernel
  std::vector<float> bias;    // out
};

class NetworkWeights {
 public:
  // Reads the state_dict of `file` (see FindStateDict); `source` names it in errors.
  NetworkWeights(torchio::TorchFile file, const std::string& source);

  // `conv` + ".weight" (out, in, k, k) [+ ".bias"], then the BatchNorm `bn` (weight, bias,
  // running_mean, running_var, num_batches_tracked) folded in when `bn` is not empty.
  // Padding k / 2, as every convolution of MonoLSS.
  ConvLayer Conv(const std::string& conv, const std::string& bn, int64_t out, int64_t in,
                 int64_t kernel, int64_t stride, bool bias);
  // A depthwise ConvTranspose2d weight (channels, 1, k, k), no bias.
  std::vector<float> Depthwise(const std::string& name, int64_t channels, int64_t kernel);
  // A tensor the checkpoint must hold but inference does not run (the ImageNet classifier, the
  // unused projections, att_depth, mean_size, ...).
  void Expect(const std::string& name, const std::vector<int64_t>& shape);

  // Throws monolss::Error listing every missing, unexpected and mis-shaped tensor, or else every
  // tensor that cannot be a weight.
  void Check();

 private:
  // The tensor of that name and shape, no longer available to later requests; nothing (and
  // the mismatch recorded) when missing or mis-shaped.
  std::optional<torchio::pickle::TensorRef> Claim(const std::string& name, const std::vector<int64_t>& shape);
  // Frees the tensor's storage once no untaken tensor shares it.
  void Release(const torchio::pickle::TensorRef& ref);
  void RequireFinite(const std::string& name, const std::vector<float>& values);
  std::vector<float> Take(const std::string& name, const std::vector<int64_t>& shape);

  torchio::TorchFile file_;
  std::string source_;
  std::map<std::string, torchio::pickle::TensorRef> untaken_;  // by name
  std::map<std::string, int> storage_users_;  // unreleased tensors per storage
  torchio::StateDictMismatch mismatch_;
  // Tensors whose values cannot be weights: not floating point, not finite (also after folding
  // BatchNorm), or a negative BatchNorm variance. Check() refuses the checkpoint naming them.
  std::vector<std::string> invalid_;
};

}  // namespace monolss::detect
