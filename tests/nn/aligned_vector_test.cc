// AlignedVector: small buffers start on a 64-byte cache line, buffers of 4 MB and more on a
// 2 MB page, and both keep their contents through growth and copies.
#include <cstdint>
#include <numeric>

#include <gtest/gtest.h>

#include "monolss/nn/detect/internal/aligned_vector.h"

namespace monolss::detect {
namespace {

uintptr_t Address(const float* p) { return reinterpret_cast<uintptr_t>(p); }

TEST(AlignedVector, SmallBuffersStartOnACacheLine) {
  for (const size_t n : {1, 3, 17, 1000, 100000}) {
    AlignedVector<float> v(n);
    EXPECT_EQ(Address(v.data()) % 64, 0u) << n << " floats";
  }
}

TEST(AlignedVector, LargeBuffersStartOnAHugePage) {
  AlignedVector<float> v(size_t{5} << 20);  // 20 MB
  EXPECT_EQ(Address(v.data()) % (size_t{2} << 20), 0u);
  std::iota(v.begin(), v.end(), 0.f);
  EXPECT_EQ(v[12345], 12345.f);
}

TEST(AlignedVector, GrowingAndCopyingKeepTheContents) {
  AlignedVector<float> v(10);
  std::iota(v.begin(), v.end(), 1.f);
  v.resize(size_t{2} << 20);  // 8 MB: from the small allocation to the large one
  EXPECT_EQ(Address(v.data()) % (size_t{2} << 20), 0u);
  EXPECT_EQ(v[9], 10.f);
  EXPECT_EQ(v[10], 0.f);
  const AlignedVector<float> copy = v;
  EXPECT_EQ(copy[9], 10.f);
  EXPECT_EQ(Address(copy.data()) % 64, 0u);
}

}  // namespace
}  // namespace monolss::detect
