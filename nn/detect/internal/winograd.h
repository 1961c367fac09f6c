// Internal: the engine's own Winograd convolutions for padding-1 3x3 layers (oneDNN 2.6 has
// Winograd only for AVX-512, and only at stride 1). F(4x4,3x3): each 4x4 output tile comes from
// a 6x6 input tile, 36 multiplications per output channel and input channel instead of 144.
// F(6x6,3x3): 6x6 from 8x8, 64 instead of 324 (1.27x fewer than F4), but its larger transform
// coefficients round more (on the network's parity taps 1.5-2x F4's deviation), and its weights
// are 7.1x the kernel's (F4's 4x). At stride 2, 4x4 outputs from a 9x9 input tile by its four
// phases (even and odd rows and columns, which meet 2 or 1 of the kernel's taps each way) with
// F(4,2) along the 2-tap directions: 81 multiplications instead of 144, on weights 4x the kernel's.
//
//   1. input transform: every input tile of every input channel, B^T d B;
//   2. one matrix product (tiles x C) x (C x K) per point of the transformed tile;
//   3. output transform: A^T m A, plus the bias, the residual, then ReLU, into the output (or,
//      with FusePointwise, multiplied by a 1x1 convolution's weights, whose output is stored).
//
// Tiles are processed in chunks small enough for a core's cache, one chunk per OpenMP thread at
// a time. Activations are in the engine's blocked layout (nChw8c or nChw16c). Several inputs are
// one convolution of their concatenation along channels (their transformed tiles side by side).
//
// The kernels exist three times, chosen when the convolution is built: portable C++ (the
// reference in tests), AVX2+FMA and AVX-512F; a path runs only on a CPU that reports it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "monolss/nn/detect/convolution_algorithm.h"
#include "monolss/nn/detect/internal/aligned_vector.h"
#include "monolss/nn/detect/internal/vector_isa.h"

namespace monolss::detect {

// Per-thread scratch buffers, shared by convolutions that never run at the same time (a graph's).
using WinogradScratch = std::vector<AlignedVector<float>>;

// How WinogradConv keeps its weights. kTransformed: every point's weights, transformed once
// (F4 4x, F6 7.1x the 3x3 kernels' memory). kKernels: the 3x3 kernels themselves (stride 1
// only), which each run transforms block by block as its products use them: per kernel and 16
// output channels about 90 vector operations (F4), against 36 multiply-adds per tile in the
// products. Worth it where the transformed weights are large for the tiles they serve (backbone
// level 5: 37 MB per layer for 30 tiles), whose reading from memory then bounds the layer.
enum class WinogradWeights { kTransformed, kKernels };

// Whether WinogradConv runs these channel counts in a layout of `block` channels: the output's
// and every input's multiples of 16 and of `block` (8 or 16).
bool WinogradRuns(int64_t out_channels, const std::vector<int64_t>& in_channels_of, int block);

class WinogradConv {
 public:
  // `weight` OIHW (out_channels, in_channels, 3, 3), `bias` (out_channels); the inputs are
  // `height` x `width` in a layout of `block` channels (8 or 16), the output as large at stride 1
  // and (height - 1) / 2 + 1 x (width - 1) / 2 + 1 at `stride` 2; `output_tile` 4 (F(4x4,3x3))
  // or 6 (F(6x6,3x3), stride 1 only); `kept` as above (kKernels: stride 1 only). The channels
  // must be ones WinogradRuns accepts and `isa` must run on this CPU (std::invalid_argument
  // otherwise).
  WinogradConv(const std::vector<float>& weight, const std::vector<float>& bias, int64_t out_channels,
               int64_t in_channels, int64_t height, int64_t width, int block, VectorIsa isa, int output_tile = 4,
               int stride = 1, WinogradWeights kept = WinogradWeights::kTransformed,
               std::shared_ptr<WinogradScratch> scratch = std::make_shared<WinogradScratch>());

  // From now on Run stores, instead of the convolution's output, a 1x1 convolution of it:
  // `weight` (channels, out_channels), `bias` (channels), `channels` no more than the layout's
  // block. The 3x3's output (31 MB for the heatmap head's hidden layer) is then never written.
  void FusePointwise(const std::vector<float>& weight, const std::vector<float>& bias, int64_t channels);

  // out = relu?(conv(concat(inputs)) + bias [+ residual]); inputs[i] has in_channels_of[i]
  // channels (summing to in_channels); `residual` (may be null) and `out` have out_channels
  // (with FusePointwise, `out` has its channels: out's first block, the rest of it zero).
  // `out` must not alias an input or the residual. `rows` (stride 1 only; 0: the height it was
  // built for): this call's input and output height, for images of varying height (the weights
  // do not depend on it).
  void Run(const std::vector<const float*>& inputs, const std::vector<int64_t>& in_channels_of,
           const float* residual, float* out, bool relu, int64_t rows = 0);

  VectorIsa isa() const { return isa_; }
  int output_tile() const { return output_tile_; }
  int stride() const { return stride_; }
  size_t weight_bytes() const { return weights_.size() * sizeof(float); }

 private:
  int64_t out_channels_, in_channels_, in_height_, in_width_, height_, width_;  // height_, width_: the output's
  int block_;
  VectorIsa isa_;
  int output_tile_, stride_;
  WinogradWeights kept_;
  // kTransformed: [points, or matrices at stride 2][out/16][in][16]; kKernels: [out/16][in][9][16]
  AlignedVector<float> weights_;
  std::vector<float> bias_;
  std::vector<float> head_weights_, head_bias_;  // FusePointwise's (empty without)
  std::shared_ptr<WinogradScratch> scratch_;  // per thread: transformed inputs and products
};

}  // namespace monolss::detect
