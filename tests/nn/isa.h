// Which instruction sets a parity test ran with, so that a failure says where: the CPU's own,
// oneDNN's effective one (ONEDNN_MAX_CPU_ISA caps it) and, in torch-linked tests, ATen's kernel
// level (ATEN_CPU_CAPABILITY caps it). The fixtures were recorded on an AVX-512 machine; ctest
// also runs the parity tests with both variables forced to AVX2 and lower (tests/CMakeLists.txt).
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace monolss::testing {

// E.g. "CPU avx512f avx2 fma; oneDNN avx512_core (ONEDNN_MAX_CPU_ISA unset)".
std::string IsaDescription();

// Prints the ISA line (plus `extra`, e.g. ATen's capability) once before the tests and records
// it as the test program's "isa" property; ctest shows it with a failing test's output.
class IsaEnvironment : public ::testing::Environment {
 public:
  explicit IsaEnvironment(std::function<std::string()> extra = {}) : extra_(std::move(extra)) {}
  void SetUp() override;

 private:
  std::function<std::string()> extra_;
};

}  // namespace monolss::testing
