#include "tests/nn/fixture_tensors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "monolss/nn/torchio/state_dict.h"
#include "tests/core/test_support.h"
#include "tests/nn/near_ties.h"

namespace monolss::testing {

std::string FixturePath(const std::string& name) {
  return SharedDir() + "/fixtures/monolss_reference/" + name;
}

FixtureFile::FixtureFile(const std::string& name) : file_(torchio::ReadTorchFile(FixturePath(name))) {}

FixtureTensor FixtureFile::Get(const std::string& key) const {
  const torchio::pickle::ValuePtr v = file_.root->Get(key);
  if (!v || v->kind != torchio::pickle::Value::Kind::kTensor) throw std::runtime_error("no tap " + key);
  return {v->tensor.sizes, torchio::TensorAsFloats(file_, v->tensor)};
}

::testing::AssertionResult AllClose(const std::string& what, const std::vector<float>& got,
                                    const std::vector<float>& want, double rtol, double atol) {
  if (got.size() != want.size()) {
    return ::testing::AssertionFailure()
           << what << ": sizes differ: " << got.size() << " vs " << want.size();
  }
  double worst = 0, scale = 0, used = 0;
  size_t at = 0, bad = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    const double diff = std::abs(static_cast<double>(got[i]) - want[i]);
    const double tolerance = atol + rtol * std::abs(want[i]);
    if (!(diff <= tolerance)) ++bad;
    if (tolerance > 0) used = std::max(used, diff / tolerance);
    if (!(diff <= worst)) worst = diff, at = i;
    scale = std::max(scale, std::abs(static_cast<double>(want[i])));
  }
  PrintParity(what, worst, scale, atol, rtol);
  std::printf("[  PARITY  ] %s: %.0f %% of its tolerance used at most\n", what.c_str(), 100 * used);
  if (bad == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << what << ": " << bad << " of " << got.size() << " elements differ; worst at " << at
         << ": " << got[at] << " vs " << want[at] << " (diff " << worst << ")";
}

}  // namespace monolss::testing
