// AlignedVector: its data starts on a 64-byte cache line at every size, also after growing
// and copying, with its contents kept.
#include <cstdint>
#include <numeric>

#include <gtest/gtest.h>

#include "monolss/nn/detect/internal/aligned_vector.h"

namespace monolss::detect {
namespace {

uintptr_t Address(const float* p) { return reinterpret_cast<uintptr_t>(p); }

TEST(AlignedVector, DataStartsOnACacheLine) {
  for (const size_t n : {size_t{1}, size_t{3}, size_t{17}, size_t{1000}, size_t{100000}, size_t{5} << 20}) {
    AlignedVector<float> v(n);
    EXPECT_EQ(Address(v.data()) % 64, 0u) << n << " floats";
  }
}

TEST(AlignedVector, GrowingAndCopyingKeepTheContents) {
  AlignedVector<float> v(10);
  std::iota(v.begin(), v.end(), 1.f);
  v.resize(size_t{2} << 20);  // 8 MB: from a small allocation to one malloc would map
  EXPECT_EQ(Address(v.data()) % 64, 0u);
  EXPECT_EQ(v[9], 10.f);
  EXPECT_EQ(v[10], 0.f);
  const AlignedVector<float> copy = v;
  EXPECT_EQ(copy[9], 10.f);
  EXPECT_EQ(Address(copy.data()) % 64, 0u);
}

}  // namespace
}  // namespace monolss::detect
