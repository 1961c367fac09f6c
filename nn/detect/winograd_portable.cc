// The portable Winograd kernels: one float at a time, the reference the vector paths are tested
// against.
#include "monolss/nn/detect/internal/winograd_chunk.h"

namespace monolss::detect {
namespace winograd_portable {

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

#include "monolss/nn/detect/winograd_kernels.inc"

}  // namespace winograd_portable

void RunWinogradChunkPortable(const WinogradChunk& chunk) { winograd_portable::RunChunk(chunk); }

}  // namespace monolss::detect
