// Internal (torch): the dense part of the network for inference (backbone, neck, heatmap head)
// as one chain of oneDNN primitives in a blocked layout (nChw16c), built once per input shape
// from the BatchNorm-folded weights. What it gains over LibTorch's layer-by-layer convolutions:
// Winograd F(4x4,3x3) for the stride-1 3x3 convolutions, ReLU, residual additions and channel
// concatenations fused into the convolutions (a convolution of a concatenation is the sum of
// convolutions of its parts), and buffers allocated once, shared by tensors whose lifetimes do
// not overlap.
#pragma once

#include <cstdint>
#include <memory>

#include <torch/torch.h>

namespace monolss::nn {

class MonoLssNetImpl;
struct DenseOutputs;

class DnnlDense {
 public:
  // The net must be fused (FuseForInference); its weights are copied in.
  DnnlDense(MonoLssNetImpl& net, int64_t batch, int64_t height, int64_t width, bool winograd);
  ~DnnlDense();
  bool Accepts(const torch::Tensor& input) const;
  // input (B,3,H,W) float; returns backbone_level5, feature and heatmap_logits, NCHW.
  DenseOutputs Run(const torch::Tensor& input);

 private:
  friend struct DnnlBuilder;
  struct Graph;
  std::unique_ptr<Graph> graph_;
};

}  // namespace monolss::nn
