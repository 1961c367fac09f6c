// Internal to the Winograd convolution (winograd.h): one chunk of output tiles, as its kernels
// (portable, AVX2, AVX-512) receive it. Plain data only: this header is shared by translation
// units compiled for different instruction sets.
#pragma once

#include <cstdint>

namespace monolss::detect {

// The stride-2 tile (S2 in the kernels): products per tile, and the distinct weight matrices
// they use.
constexpr int kStrideTwoPoints = 81, kStrideTwoMatrices = 36;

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
  const float* weights;   // [matrices][out_channels / 16][in_channels][16] (one per point but at stride 2)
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
  int64_t transformed_stride, products_stride;
};

void RunWinogradChunkPortable(const WinogradChunk& chunk);
void RunWinogradChunkAvx2(const WinogradChunk& chunk);
void RunWinogradChunkAvx512(const WinogradChunk& chunk);

}  // namespace monolss::detect
