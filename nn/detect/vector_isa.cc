#include "monolss/nn/detect/internal/vector_isa.h"

namespace monolss::detect {

bool CpuRuns(VectorIsa isa) {
  switch (isa) {
    case VectorIsa::kAvx512:
      return __builtin_cpu_supports("avx512f");
    case VectorIsa::kAvx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case VectorIsa::kPortable:
      break;
  }
  return true;
}

VectorIsa BestVectorIsa(int block, VectorIsa cap) {
  if (cap >= VectorIsa::kAvx512 && block % 16 == 0 && CpuRuns(VectorIsa::kAvx512)) return VectorIsa::kAvx512;
  if (cap >= VectorIsa::kAvx2 && CpuRuns(VectorIsa::kAvx2)) return VectorIsa::kAvx2;
  return VectorIsa::kPortable;
}

const char* VectorIsaName(VectorIsa isa) {
  switch (isa) {
    case VectorIsa::kAvx512:
      return "avx512";
    case VectorIsa::kAvx2:
      return "avx2";
    case VectorIsa::kPortable:
      break;
  }
  return "portable";
}

int VectorLanes(VectorIsa isa) { return isa == VectorIsa::kAvx512 ? 16 : isa == VectorIsa::kAvx2 ? 8 : 1; }

}  // namespace monolss::detect
