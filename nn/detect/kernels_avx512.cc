// The AVX-512F kernels of the engine's own convolutions (this file is compiled with -mavx512f;
// it runs only where the CPU reports it): 16 channels per vector. Winograd: a 6 x 32 register
// block in the products (two panels: 8 loads per 12 FMAs, where 12 x 16 took 13 per 12: the
// network's layers 99 against 128 ms on a Zen 5), its totals in registers beside the partial
// sums. The direct kernel: 12 pixels x 16 channels.
#include <immintrin.h>

#include "monolss/nn/detect/internal/stem_rows.h"
#include "monolss/nn/detect/internal/winograd_chunk.h"

namespace monolss::detect {
namespace kernels_avx512 {

struct Simd {
  using V = __m512;
  static constexpr int L = 16;
  static V Load(const float* p) { return _mm512_loadu_ps(p); }
  static void Store(float* p, V v) { _mm512_storeu_ps(p, v); }
  static V Zero() { return _mm512_setzero_ps(); }
  static V Set1(float x) { return _mm512_set1_ps(x); }
  static V Add(V a, V b) { return _mm512_add_ps(a, b); }
  static V Sub(V a, V b) { return _mm512_sub_ps(a, b); }
  static V Mul(V a, V b) { return _mm512_mul_ps(a, b); }
  static V Max(V a, V b) { return _mm512_max_ps(a, b); }
  static V Fma(V a, V b, V c) { return _mm512_fmadd_ps(a, b, c); }
};
constexpr int kRows = 6, kPanels = 2;
constexpr bool kTotalsInRegisters = true;
constexpr int kKernelBlockChannels = 128;
constexpr int kStemPixels = 12;
constexpr bool kStemUnrollTaps = true;

#include "monolss/nn/detect/winograd_kernels.inc"
#include "monolss/nn/detect/stem_kernels.inc"

}  // namespace kernels_avx512

void RunWinogradChunkAvx512(const WinogradChunk& chunk) { kernels_avx512::RunChunk(chunk); }
void RunStemRowsAvx512(const StemRows& rows) { kernels_avx512::RunStemRows(rows); }

}  // namespace monolss::detect
