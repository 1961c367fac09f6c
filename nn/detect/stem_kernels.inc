// The direct convolution's kernel (stem_conv.h: the 7x7 on the image, the 16-channel 3x3 after
// it) for one band of output rows (stem_rows.h), written once for any vector width. Included by
// each instruction-set translation unit after winograd_kernels.inc (its Simd, V and L), with
//   constexpr int kStemPixels;       // output pixels of the register block (each 16 channels)
//   constexpr bool kStemUnrollTaps;  // whether a kernel row's taps are unrolled (measured per
//                                    // path: unrolled, AVX2's 16 registers spill)
// Direct: every output is the sum over the input channels and the taps, tap by tap, with
// 16 channels per register block and the input values broadcast.

constexpr int kStemVectors = 16 / L;

// One tap (a column of the kernel) for the block: acc[r] += row[(x + r) * IB] * w, with `x`
// the block's first input column of the tap (outside the image: 0, when `Edge`) and IB the
// input's channels per block (1: plain).
template <int IB, bool Edge>
inline void StemTap(const float* row, int64_t x, int64_t width, const float* w, V (&acc)[kStemPixels][kStemVectors]) {
  V b[kStemVectors];
  for (int v = 0; v < kStemVectors; ++v) b[v] = Simd::Load(w + v * L);
  for (int r = 0; r < kStemPixels; ++r) {
    const int64_t ix = x + r;
    const V a = Simd::Set1(!Edge || (ix >= 0 && ix < width) ? row[ix * IB] : 0.f);
    for (int v = 0; v < kStemVectors; ++v) acc[r][v] = Simd::Fma(a, b[v], acc[r][v]);
  }
}

// kStemPixels pixels from (y, x0) of output channels first_out..first_out + 15 of a K x K
// kernel over an input of IB channels per block; `to[v]`: where vector v of the block's first
// pixel goes. `Edge`: some of the block's taps fall outside the image (read as 0) or some
// pixels past its right side (not stored). K is a constant: with a variable one GCC unrolled
// the tap loop by 3, into spills.
template <int K, int IB, bool Edge>
inline void StemBlock(const StemRows& s, int64_t y, int64_t x0, int64_t first_out, float* const* to) {
  constexpr int pad = K / 2;
  V acc[kStemPixels][kStemVectors];
  for (int r = 0; r < kStemPixels; ++r) {
    for (int v = 0; v < kStemVectors; ++v) acc[r][v] = Simd::Load(s.bias + first_out + v * L);
  }
  // The kernel rows inside the image. Blocked input: fixed before the loops (tested inside,
  // GCC stored AVX-512's accumulators to the stack on every row: 1.4x slower). Plain: tested
  // inside (fixed before, AVX2's 7x7 spilled: 1.3x slower).
  const int first_i = IB > 1 && y < pad ? static_cast<int>(pad - y) : 0;
  const int end_i = IB > 1 && y + K - pad > s.height ? static_cast<int>(s.height - y + pad) : K;
  for (int64_t c = 0; c < s.in_channels; ++c) {
    for (int i = first_i; i < end_i; ++i) {
      const int64_t iy = y + i - pad;
      if (IB == 1 && (iy < 0 || iy >= s.height)) continue;
      const float* row = s.input + ((c / IB * s.height + iy) * s.width) * IB + c % IB;
      const float* w = s.weights + (c * K + i) * K * s.out_channels + first_out;
      if constexpr (kStemUnrollTaps) {
#pragma GCC unroll 7
        for (int j = 0; j < K; ++j) StemTap<IB, Edge>(row, x0 + j - pad, s.width, w + j * s.out_channels, acc);
      } else {
#pragma GCC unroll 1
        for (int j = 0; j < K; ++j) StemTap<IB, Edge>(row, x0 + j - pad, s.width, w + j * s.out_channels, acc);
      }
    }
  }
  const bool relu = s.relu;
  const int64_t step = s.block;
  for (int r = 0; r < kStemPixels; ++r) {
    if (Edge && x0 + r >= s.width) break;
    for (int v = 0; v < kStemVectors; ++v) Simd::Store(to[v] + r * step, relu ? Simd::Max(acc[r][v], Simd::Zero()) : acc[r][v]);
  }
}

template <int K, int IB>
inline void RunStemRowsOf(const StemRows& s) {
  constexpr int pad = K / 2;
  const int64_t plane = s.height * s.width * s.block;
  for (int64_t y = s.first_row; y < s.first_row + s.num_rows; ++y) {
    for (int64_t first_out = 0; first_out < s.out_channels; first_out += 16) {
      float* to[kStemVectors];
      for (int v = 0; v < kStemVectors; ++v) {
        const int64_t ch = first_out + v * L;
        to[v] = s.out + ch / s.block * plane + y * s.width * s.block + ch % s.block;
      }
      for (int64_t x0 = 0; x0 < s.width; x0 += kStemPixels) {
        float* at[kStemVectors];
        for (int v = 0; v < kStemVectors; ++v) at[v] = to[v] + x0 * s.block;
        if (x0 >= pad && x0 + kStemPixels + pad <= s.width) {
          StemBlock<K, IB, false>(s, y, x0, first_out, at);
        } else {
          StemBlock<K, IB, true>(s, y, x0, first_out, at);
        }
      }
    }
  }
}

inline void RunStemRows(const StemRows& s) {
  if (s.input_block == 16) return RunStemRowsOf<3, 16>(s);
  if (s.input_block == 8) return RunStemRowsOf<3, 8>(s);
  switch (s.kernel) {
    case 3:
      return RunStemRowsOf<3, 1>(s);
    case 5:
      return RunStemRowsOf<5, 1>(s);
    default:
      return RunStemRowsOf<7, 1>(s);
  }
}
