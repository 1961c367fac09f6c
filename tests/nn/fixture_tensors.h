// Test helper: the official implementation's tensors in ../shared/fixtures/monolss_reference,
// read without LibTorch, and float comparisons with the fixture README's tolerances.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "monolss/nn/torchio/torch_file.h"

namespace monolss::testing {

std::string FixturePath(const std::string& name);

struct FixtureTensor {
  std::vector<int64_t> sizes;
  std::vector<float> values;  // row-major
};

class FixtureFile {
 public:
  explicit FixtureFile(const std::string& name);
  FixtureTensor Get(const std::string& key) const;

 private:
  torchio::TorchFile file_;
};

// Fails (naming `what`, the worst element and its difference) unless every |got - want| <=
// atol + rtol * |want|. Prints the largest difference either way: the logs of the runs on each
// instruction set are the measured spread that the tolerances are set from.
::testing::AssertionResult AllClose(const std::string& what, const std::vector<float>& got,
                                    const std::vector<float>& want, double rtol, double atol);

}  // namespace monolss::testing
