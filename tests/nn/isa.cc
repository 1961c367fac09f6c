#include "tests/nn/isa.h"

#include <cstdio>
#include <cstdlib>
#include <oneapi/dnnl/dnnl.hpp>
#include <utility>

namespace monolss::testing {
namespace {

std::string OneDnnIsaName(dnnl::cpu_isa isa) {
  switch (isa) {
    case dnnl::cpu_isa::sse41:
      return "sse41";
    case dnnl::cpu_isa::avx:
      return "avx";
    case dnnl::cpu_isa::avx2:
      return "avx2";
    case dnnl::cpu_isa::avx2_vnni:
      return "avx2_vnni";
    case dnnl::cpu_isa::avx512_core:
      return "avx512_core";
    case dnnl::cpu_isa::avx512_core_vnni:
      return "avx512_core_vnni";
    case dnnl::cpu_isa::avx512_core_bf16:
      return "avx512_core_bf16";
    case dnnl::cpu_isa::avx512_core_amx:
      return "avx512_core_amx";
    default:
      return "other (" + std::to_string(static_cast<int>(isa)) + ")";
  }
}

// 2 SSE4.1, 4 AVX, 6 AVX2, 7 AVX2 with VNNI, 8 AVX-512: of the CPU, and of a ONEDNN_MAX_CPU_ISA
// value (0: none or unknown).
int CpuIsaLevel() {
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
      __builtin_cpu_supports("avx512dq")) {
    return 8;
  }
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return __builtin_cpu_supports("avxvnni") ? 7 : 6;
  return __builtin_cpu_supports("avx") ? 4 : 2;
}

int CappedIsaLevel(const char* cap) {
  const std::string c = cap ? cap : "";
  const auto starts = [&](const char* prefix) { return c.rfind(prefix, 0) == 0; };
  if (starts("AVX512") || starts("AVX10")) return 8;
  if (starts("AVX2_VNNI")) return 7;
  if (starts("AVX2")) return 6;
  if (starts("AVX")) return 4;
  return starts("SSE41") ? 2 : 0;
}

std::string EnvOrUnset(const char* name) {
  const char* v = std::getenv(name);
  return std::string(name) + (v ? std::string("=") + v : " unset");
}

}  // namespace

std::string IsaDescription() {
  // __builtin_cpu_supports takes only literals.
  const std::pair<const char*, bool> flags[] = {{"avx512f", __builtin_cpu_supports("avx512f")},
                                                {"avx512bw", __builtin_cpu_supports("avx512bw")},
                                                {"avx512vl", __builtin_cpu_supports("avx512vl")},
                                                {"avx512dq", __builtin_cpu_supports("avx512dq")},
                                                {"avx2", __builtin_cpu_supports("avx2")},
                                                {"fma", __builtin_cpu_supports("fma")},
                                                {"avx", __builtin_cpu_supports("avx")},
                                                {"sse4.1", __builtin_cpu_supports("sse4.1")}};
  std::string cpu = "CPU";
  for (const auto& [name, supported] : flags) {
    if (supported) cpu += std::string(" ") + name;
  }
  return cpu + "; oneDNN " + OneDnnIsaName(dnnl::get_effective_cpu_isa()) + " (" +
         EnvOrUnset("ONEDNN_MAX_CPU_ISA") + ")";
}

void IsaEnvironment::SetUp() {
  // A cap at or above this CPU's own instruction set changes nothing, and the run without it
  // checks the same: ctest's @avx2 variants on an AVX2 machine skip, saying so.
  const char* cap = std::getenv("ONEDNN_MAX_CPU_ISA");
  if (CappedIsaLevel(cap) >= CpuIsaLevel()) {
    GTEST_SKIP() << "ONEDNN_MAX_CPU_ISA=" << cap << " is not below this CPU's own instruction set ("
                 << IsaDescription() << "): the run without it covered these tests";
  }
  std::string line = IsaDescription();
  if (extra_) line += "; " + extra_();
  std::printf("[   ISA    ] %s\n", line.c_str());
  std::fflush(stdout);
  ::testing::Test::RecordProperty("isa", line);
}

}  // namespace monolss::testing
