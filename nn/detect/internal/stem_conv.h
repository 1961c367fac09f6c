// Internal: the engine's own direct convolution for the network's two full-resolution layers,
// the 7x7 of 3 to 16 channels on the image and the 3x3 of 16 to 16 after it (backbone.level0),
// both at 1280 x 384. oneDNN 2.6 runs the first at 42 GMAC/s on AVX2 (a Zen 5 with oneDNN
// capped at AVX2; ~35 on an AVX2 Zen 3): 28 ms, 12 % of the dense graph. On the second,
// Winograd saves little (its transforms of 16 channels cost as much as the products).
// Its input is the plain CHW image or the engine's blocked layout (nChw8c or nChw16c), its
// output the blocked layout. Each output is its bias plus the sum over the input channels and
// the taps, tap by tap; a register block holds 16 output channels of a few neighbouring pixels
// while every tap's input value is broadcast. Bands of rows run on the calling thread's OpenMP
// threads.
//
// The kernels exist three times like the Winograd ones (winograd.h): portable C++ (the
// reference in tests), AVX2+FMA and AVX-512F.
#pragma once

#include <cstdint>
#include <vector>

#include "monolss/nn/detect/convolution_algorithm.h"
#include "monolss/nn/detect/internal/aligned_vector.h"

namespace monolss::detect {

// Whether StemConv runs this layer: stride 1, padding kernel / 2, out_channels a multiple of 16,
// and either a plain input (`input_block` 1) of few channels (at most 4) and a kernel of 3, 5
// or 7, or a blocked input (`input_block` 8 or 16, in_channels a multiple of it) and a 3x3.
bool StemConvRuns(int64_t in_channels, int64_t out_channels, int64_t kernel, int64_t stride, int64_t padding,
                  int64_t input_block = 1);

class StemConv {
 public:
  // `weight` OIHW (out_channels, in_channels, kernel, kernel), `bias` (out_channels); the input
  // is height x width in a layout of `input_block` channels (1: plain), the output in one of
  // `block` channels (8 or 16). The layer must be one StemConvRuns accepts and `isa` must run
  // on this CPU (std::invalid_argument otherwise).
  StemConv(const std::vector<float>& weight, const std::vector<float>& bias, int64_t out_channels,
           int64_t in_channels, int kernel, int64_t height, int64_t width, int block, VectorIsa isa,
           int input_block = 1);

  // out = relu?(conv(input) + bias). `out` must not alias `input`.
  void Run(const float* input, float* out, bool relu) const;

  VectorIsa isa() const { return isa_; }

 private:
  int64_t out_channels_, in_channels_, height_, width_;
  int kernel_, block_, input_block_;
  VectorIsa isa_;
  AlignedVector<float> weights_;  // [in][kernel][kernel][out]
  std::vector<float> bias_;
};

}  // namespace monolss::detect
