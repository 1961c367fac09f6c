// Internal to the Winograd convolution (winograd.h): one chunk of output tiles, as its kernels
// (portable, AVX2, AVX-512) receive it. Plain data only: this header is shared by translation
// units compiled for different instruction sets.
#pragma once

#include <cstdint>

namespace monolss::detect {

// The stride-2 tile (S2 in the kernels): products per tile, and the distinct weight matrices
// they use.
constexpr int kStrideTwoPoints = 81, kStrideTwoMatrices = 36;

// With the kernels kept (WinogradWeights::kKernels): the products transform them in blocks of
// up to this many panels of 16 output channels (the products' register block: 1 on AVX2, 2 on
// AVX-512) and input channels, all points of a block at once, which stays in the L2 cache while
// every point's product uses it. Each path takes its own number of channels
// (kKernelBlockChannels in its kernels): 128 with AVX-512, whose CPUs have 1-2 MB of L2 (with
// 64 the kept layers took up to 7 % longer on a Zen 5, the products' sums being shorter); 64 on
// AVX2, so that a block (F4: 148 KB) and the chunk's tiles of its channels (backbone level 5:
// 276 KB) fit the 512 KB of a Zen 3 (on the Zen 5's AVX2 path 64 and 128 took the same time).
constexpr int kWeightBlockPanels = 2, kWeightBlockChannels = 128;
// Floats from one point of a weight block to the next: one cache line more than its weights,
// an odd number of lines, so that the points of one kernel do not all fall into one set of the
// L1 cache (8 KB apart, backbone level 5's blocks took 3.5 against 2.2 ms in the network).
constexpr int64_t WeightBlockPointStep(int64_t panels, int64_t channels) { return (panels * channels + 1) * 16; }

struct WinogradChunk {
  int64_t height, width, tiles_wide;  // the output's size; tiles per row of it
  int64_t in_height, in_width;        // the inputs' size (the output's at stride 1)
  int64_t block;                      // channels per block of the layout (8 or 16)
  int output_tile;                    // 4: F(4x4,3x3), 36 points; 6: F(6x6,3x3), 64 points
  int stride;                         // 2: output_tile 4, by phases (S2 in the kernels), 81 points
  int num_inputs;
  const float* const* inputs;     // num_inputs tensors, concatenated along channels
  const int64_t* input_channels;  // of each input
  int64_t in_channels;            // their sum
  int64_t out_channels;
  const float* weights;   // [matrices][out_channels / 16][in_channels][16] (one per point but at stride 2),
                          // or with `kernels_kept` the 3x3 kernels: [out_channels / 16][in_channels][9][16]
  bool kernels_kept;
  const float* bias;      // [out_channels]
  const float* residual;  // like out, or null
  float* out;
  bool relu;
  // With `heads` > 0, a 1x1 convolution of the output (after ReLU) is what is stored instead:
  // its `heads` channels (no more than `block`) in out's first block, the rest zero.
  int heads;
  const float* head_weights;  // [heads][out_channels]
  const float* head_bias;     // [heads]
  int64_t first_tile, num_tiles;  // the chunk's tiles, row-major over the output
  int64_t first_out, num_out;     // the chunk's output channels (multiples of 16)
  int64_t pass_channels;          // output channels per pass (a multiple of 16)
  // Scratch, point-major: point p's tiles at transformed + p * transformed_stride, each tile's
  // channels contiguous (in_channels of them; pass_channels in products). The strides are padded
  // off multiples of 4 KB, where the points would fall into one set of the L1 cache.
  float* transformed;
  float* products;
  float* head_sums;  // with heads: [tile][position in the tile][head][vector lanes]
  float* weight_block;  // with kernels_kept: [point][panel][input channel][16] of one block
  int64_t transformed_stride, products_stride;
};

void RunWinogradChunkPortable(const WinogradChunk& chunk);
void RunWinogradChunkAvx2(const WinogradChunk& chunk);
void RunWinogradChunkAvx512(const WinogradChunk& chunk);

}  // namespace monolss::detect
