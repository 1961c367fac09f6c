// The portable kernels of the engine's own convolutions (Winograd, direct): one float at a time,
// the reference the vector paths are tested against.
#include "monolss/nn/detect/internal/stem_rows.h"
#include "monolss/nn/detect/internal/winograd_chunk.h"

namespace monolss::detect {
namespace kernels_portable {

struct Simd {
  using V = float;
  static constexpr int L = 1;
  static V Load(const float* p) { return *p; }
  static void Store(float* p, V v) { *p = v; }
  static V Zero() { return 0.f; }
  static V Set1(float x) { return x; }
  static V Add(V a, V b) { return a + b; }
  static V Sub(V a, V b) { return a - b; }
  static V Mul(V a, V b) { return a * b; }
  static V Max(V a, V b) { return a > b ? a : b; }
  static V Fma(V a, V b, V c) { return a * b + c; }
};
constexpr int kRows = 1, kPanels = 1;
constexpr bool kTotalsInRegisters = true;
constexpr int kKernelBlockChannels = 64;
constexpr int kStemPixels = 4;
constexpr bool kStemUnrollTaps = false;

#include "monolss/nn/detect/winograd_kernels.inc"
#include "monolss/nn/detect/stem_kernels.inc"

}  // namespace kernels_portable

void RunWinogradChunkPortable(const WinogradChunk& chunk) { kernels_portable::RunChunk(chunk); }
void RunStemRowsPortable(const StemRows& rows) { kernels_portable::RunStemRows(rows); }

}  // namespace monolss::detect
