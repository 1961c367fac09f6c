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
  std::string line = IsaDescription();
  if (extra_) line += "; " + extra_();
  std::printf("[   ISA    ] %s\n", line.c_str());
  std::fflush(stdout);
  ::testing::Test::RecordProperty("isa", line);
}

}  // namespace monolss::testing
