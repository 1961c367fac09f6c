// Internal to the stem convolution (stem_conv.h): one band of output rows, as its kernels
// (portable, AVX2, AVX-512) receive it. Plain data only: this header is shared by translation
// units compiled for different instruction sets.
#pragma once

#include <cstdint>

namespace monolss::detect {

struct StemRows {
  const float* input;  // in_channels x height x width in a layout of `input_block` channels
  int64_t input_block;  // 1: plain (NCHW of one image); 8 or 16: blocked (nChw8c, nChw16c)
  int64_t in_channels, height, width;
  int kernel;             // 3, 5 or 7 (blocked input: 3); stride 1, padding kernel / 2: the
                          // output is height x width
  const float* weights;   // [in_channels][kernel][kernel][out_channels]
  const float* bias;      // [out_channels]
  int64_t out_channels;   // a multiple of 16
  float* out;             // in a layout of `block` channels (8 or 16)
  int64_t block;
  bool relu;
  int64_t first_row, num_rows;
};

void RunStemRowsPortable(const StemRows& rows);
void RunStemRowsAvx2(const StemRows& rows);
void RunStemRowsAvx512(const StemRows& rows);

}  // namespace monolss::detect
