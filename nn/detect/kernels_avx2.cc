// The AVX2+FMA kernels of the engine's own convolutions (this file is compiled with -mavx2
// -mfma; it runs only where the CPU reports both): 8 channels per vector. Winograd: a 6 x 16
// register block in the products; its 16 registers hold the partial sums only, the totals are
// added up in the products (2 % slower). The direct kernel: 5 pixels x 16 channels.
#include <immintrin.h>

#include "monolss/nn/detect/internal/stem_rows.h"
#include "monolss/nn/detect/internal/winograd_chunk.h"

namespace monolss::detect {
namespace kernels_avx2 {

struct Simd {
  using V = __m256;
  static constexpr int L = 8;
  static V Load(const float* p) { return _mm256_loadu_ps(p); }
  static void Store(float* p, V v) { _mm256_storeu_ps(p, v); }
  static V Zero() { return _mm256_setzero_ps(); }
  static V Set1(float x) { return _mm256_set1_ps(x); }
  static V Add(V a, V b) { return _mm256_add_ps(a, b); }
  static V Sub(V a, V b) { return _mm256_sub_ps(a, b); }
  static V Mul(V a, V b) { return _mm256_mul_ps(a, b); }
  static V Max(V a, V b) { return _mm256_max_ps(a, b); }
  static V Fma(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
};
constexpr int kRows = 6, kPanels = 1;
constexpr bool kTotalsInRegisters = false;
constexpr int kKernelBlockChannels = 64;
constexpr int kStemPixels = 5;
constexpr bool kStemUnrollTaps = false;

#include "monolss/nn/detect/winograd_kernels.inc"
#include "monolss/nn/detect/stem_kernels.inc"

}  // namespace kernels_avx2

void RunWinogradChunkAvx2(const WinogradChunk& chunk) { kernels_avx2::RunChunk(chunk); }
void RunStemRowsAvx2(const StemRows& rows) { kernels_avx2::RunStemRows(rows); }

}  // namespace monolss::detect
