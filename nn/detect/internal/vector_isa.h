// Internal: which instruction-set path of the engine's own kernels (Winograd, stem) this CPU
// runs.
#pragma once

#include "monolss/nn/detect/convolution_algorithm.h"

namespace monolss::detect {

// The best path this CPU runs for a layout of `block` channels (AVX-512 needs 16), at most
// `cap`.
VectorIsa BestVectorIsa(int block, VectorIsa cap = VectorIsa::kAvx512);
bool CpuRuns(VectorIsa isa);
const char* VectorIsaName(VectorIsa isa);
// Floats per vector of the path: 16, 8 or 1.
int VectorLanes(VectorIsa isa);

// Of one kernel's three builds (kernels_<isa>.cc), the one of `isa`.
template <typename Kernel>
Kernel ForVectorIsa(VectorIsa isa, Kernel portable, Kernel avx2, Kernel avx512) {
  return isa == VectorIsa::kAvx512 ? avx512 : isa == VectorIsa::kAvx2 ? avx2 : portable;
}

}  // namespace monolss::detect
