// The engine's direct convolution of the full-resolution layers (the network's 7x7 of 3 to 16
// channels on the image, the 3x3 of 16 to 16 after it) against an exact (double) direct
// convolution: the network's shapes and sizes that are not multiples of the register blocks,
// kernels of 3, 5 and 7, plain and blocked inputs, ReLU on and off, both layouts, on every
// instruction-set path this CPU runs (the portable one everywhere, AVX2 also on AVX-512
// machines).
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "monolss/nn/detect/internal/stem_conv.h"
#include "monolss/nn/detect/internal/vector_isa.h"

namespace monolss::detect {
namespace {

struct Shape {
  int64_t in, out;
  int kernel;
  int64_t height, width;
  const char* what;
  bool blocked_input = false;  // in the output's layout, as in the network; else plain CHW
};

const Shape kShapes[] = {
    {3, 16, 7, 384, 1280, "backbone.base_layer (the network's)"},
    {3, 16, 7, 37, 53, "odd size"},
    {3, 32, 5, 9, 31, "5x5, two groups of 16 outputs"},
    {1, 16, 3, 4, 3, "3x3, narrower than a block"},
    {4, 16, 7, 2, 2, "smaller than the kernel"},
    {16, 16, 3, 384, 1280, "backbone.level0 (the network's)", true},
    {32, 32, 3, 13, 29, "3x3 blocked, two input blocks", true},
    {16, 16, 3, 2, 1, "3x3 blocked, smaller than the kernel", true},
};

std::vector<float> Random(size_t n, std::mt19937& rng, float scale) {
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

void CheckShape(const Shape& s, int block) {
  std::mt19937 rng(11);
  const int k = s.kernel, pad = k / 2;
  // The magnitudes of the folded network: |w| ~ 0.1, the normalised image |x| ~ 2.
  const std::vector<float> weight = Random(s.out * s.in * k * k, rng, 0.1f), bias = Random(s.out, rng, 0.5f);
  const std::vector<float> image = Random(s.in * s.height * s.width, rng, 2.f);
  const int input_block = s.blocked_input ? block : 1;
  std::vector<float> input(image.size());  // `image` in the layout of `input_block` channels
  for (int64_t c = 0; c < s.in; ++c) {
    for (int64_t at = 0; at < s.height * s.width; ++at) {
      input[(c / input_block * s.height * s.width + at) * input_block + c % input_block] =
          image[c * s.height * s.width + at];
    }
  }
  // Every pixel of the first and last pad + 1 rows and columns (the padding) and of a few rows
  // between, each with every output channel.
  std::vector<int64_t> rows, columns;
  for (int64_t y = 0; y < s.height; ++y) {
    if (y <= pad || y >= s.height - pad - 1 || y % 61 == 17) rows.push_back(y);
  }
  for (int64_t x = 0; x < s.width; ++x) columns.push_back(x);
  for (const VectorIsa isa : {VectorIsa::kPortable, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
    if (!CpuRuns(isa) || block % VectorLanes(isa) != 0) continue;
    for (const bool relu : {false, true}) {
      SCOPED_TRACE(std::string(s.what) + ", " + VectorIsaName(isa) + ", block " + std::to_string(block) +
                   (relu ? ", relu" : ""));
      const StemConv conv(weight, bias, s.out, s.in, k, s.height, s.width, block, isa, input_block);
      std::vector<float> out(s.out * s.height * s.width, NAN);
      conv.Run(input.data(), out.data(), relu);
      double worst = 0;
      for (const int64_t y : rows) {
        for (const int64_t x : columns) {
          for (int64_t o = 0; o < s.out; ++o) {
            double exact = bias[o], magnitude = std::fabs(bias[o]);
            for (int64_t c = 0; c < s.in; ++c) {
              for (int i = 0; i < k; ++i) {
                for (int j = 0; j < k; ++j) {
                  const int64_t iy = y + i - pad, ix = x + j - pad;
                  if (iy < 0 || iy >= s.height || ix < 0 || ix >= s.width) continue;
                  const double term =
                      weight[((o * s.in + c) * k + i) * k + j] * image[(c * s.height + iy) * s.width + ix];
                  exact += term;
                  magnitude += std::fabs(term);
                }
              }
            }
            if (relu) exact = std::max(0.0, exact);
            const double got = out[((o / block * s.height + y) * s.width + x) * block + o % block];
            ASSERT_TRUE(std::isfinite(got)) << "o " << o << " at (" << y << ", " << x << ")";
            // A float32 sum of k * k * in terms, one by one: a few 1e-7 of their magnitudes.
            ASSERT_LE(std::fabs(got - exact), 2e-6 * magnitude)
                << "o " << o << " at (" << y << ", " << x << "): " << got << " != " << exact;
            worst = std::max(worst, std::fabs(got - exact) / magnitude);
          }
        }
      }
      std::printf("[ STEM ] %-36s %-8s block %2d%s: largest error %.2e of the summed magnitudes\n", s.what,
                  VectorIsaName(isa), block, relu ? " relu" : "     ", worst);
    }
  }
}

TEST(StemConv, MatchesTheExactConvolutionOnEveryPath) {
  for (const Shape& s : kShapes) {
    for (const int block : {8, 16}) CheckShape(s, block);
  }
}

TEST(StemConv, LayersItCannotRunAreRefused) {
  EXPECT_TRUE(StemConvRuns(3, 16, 7, 1, 3));
  EXPECT_FALSE(StemConvRuns(3, 16, 7, 2, 3));   // stride
  EXPECT_FALSE(StemConvRuns(3, 16, 7, 1, 2));   // padding
  EXPECT_FALSE(StemConvRuns(16, 16, 3, 1, 1));  // 16 channels in plain CHW
  EXPECT_TRUE(StemConvRuns(16, 16, 3, 1, 1, 16));
  EXPECT_TRUE(StemConvRuns(16, 16, 3, 1, 1, 8));
  EXPECT_FALSE(StemConvRuns(8, 16, 3, 1, 1, 16));  // part of a block
  EXPECT_FALSE(StemConvRuns(16, 16, 5, 1, 2, 16));  // a blocked 5x5
  EXPECT_FALSE(StemConvRuns(3, 24, 7, 1, 3));   // 24 outputs
  EXPECT_FALSE(StemConvRuns(3, 16, 9, 1, 4));   // 9x9
  const std::vector<float> w(16 * 3 * 49), b(16);
  EXPECT_THROW(StemConv(w, b, 16, 3, 7, 8, 8, 4, VectorIsa::kPortable), std::invalid_argument);  // layout
  EXPECT_THROW(StemConv(w, b, 16, 3, 5, 8, 8, 8, VectorIsa::kPortable), std::invalid_argument);  // weights' size
  EXPECT_THROW(StemConv(w, b, 16, 3, 7, 8, 8, 8, VectorIsa::kAvx512), std::invalid_argument);    // 8 < 16 lanes
  if (!CpuRuns(VectorIsa::kAvx512)) {
    EXPECT_THROW(StemConv(w, b, 16, 3, 7, 8, 8, 16, VectorIsa::kAvx512), std::invalid_argument);
  }
}

}  // namespace
}  // namespace monolss::detect
