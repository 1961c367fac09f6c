// Internal: the engine's own direct convolution for the network's first layer (the 7x7 of 3 to
// 16 channels at the full 1280 x 384 input). oneDNN 2.6 runs it at 42 GMAC/s on AVX2 (a Zen 5
// with oneDNN capped at AVX2; ~35 on an AVX2 Zen 3): 28 ms, 12 % of the dense graph.
// Its input is the plain CHW image, its output the engine's blocked layout (nChw8c or
// nChw16c). Each output is its bias plus the sum over the input channels and the taps, tap by
// tap; a register block holds 16 output channels of a few neighbouring pixels while every tap's
// input value is broadcast. Bands of rows run on the calling thread's OpenMP threads.
//
// The kernels exist three times like the Winograd ones (winograd.h): portable C++ (the
// reference in tests), AVX2+FMA and AVX-512F.
#pragma once

#include <cstdint>
#include <vector>

#include "monolss/nn/detect/convolution_algorithm.h"

namespace monolss::detect {

// Whether StemConv runs this layer: stride 1, padding kernel / 2, a kernel of 3, 5 or 7, a
// plain input of few channels (at most 4), out_channels a multiple of 16.
bool StemConvRuns(int64_t in_channels, int64_t out_channels, int64_t kernel, int64_t stride, int64_t padding);

class StemConv {
 public:
  // `weight` OIHW (out_channels, in_channels, kernel, kernel), `bias` (out_channels); the image
  // is height x width, the output in a layout of `block` channels (8 or 16). The layer must be
  // one StemConvRuns accepts and `isa` must run on this CPU (std::invalid_argument otherwise).
  StemConv(const std::vector<float>& weight, const std::vector<float>& bias, int64_t out_channels,
           int64_t in_channels, int kernel, int64_t height, int64_t width, int block, VectorIsa isa);

  // out = relu?(conv(input) + bias). `out` must not alias `input`.
  void Run(const float* input, float* out, bool relu) const;

  VectorIsa isa() const { return isa_; }

 private:
  int64_t out_channels_, in_channels_, height_, width_;
  int kernel_, block_;
  VectorIsa isa_;
  std::vector<float> weights_;  // [in][kernel][kernel][out]
  std::vector<float> bias_;
};

}  // namespace monolss::detect
