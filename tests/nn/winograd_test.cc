// The engine's Winograd F(4x4,3x3) and F(6x6,3x3) convolutions (weights transformed, or their
// kernels kept), and its stride-2 one, against an exact (double) direct convolution, for every
// 3x3 layer shape of the network and sizes that are not multiples of the tiles, on every
// instruction-set path this CPU runs (the portable one everywhere, AVX2 also on AVX-512
// machines). Bias, residual, ReLU and several inputs (a convolution of their
// concatenation) included; a 1x1 convolution fused into it against the two apart.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "monolss/nn/detect/internal/thread_scope.h"
#include "monolss/nn/detect/internal/winograd.h"
#include "monolss/nn/detect/internal/winograd_layers.h"

namespace monolss::detect {
namespace {

using Shape = WinogradLayerShape;

// Every distinct stride-1 3x3 convolution of the network (winograd_layers.h), then edge cases.
std::vector<Shape> Shapes() {
  std::vector<Shape> shapes = NetworkWinogradLayers();
  shapes.push_back({{16}, 32, 13, 37, "odd size", 0});
  shapes.push_back({{32, 16}, 16, 5, 6, "odd size, two inputs", 0});
  shapes.push_back({{16}, 16, 1, 1, "one pixel", 0});
  shapes.push_back({{16}, 48, 3, 9, "smaller than a tile", 0});
  return shapes;
}

// Every stride-2 3x3 convolution of the network, then inputs of odd and even sizes that are not
// multiples of the 8 input rows and columns a tile advances by.
std::vector<Shape> StrideTwoShapes() {
  std::vector<Shape> shapes = NetworkStrideTwoLayers();
  shapes.push_back({{16}, 32, 13, 37, "odd size", 0});
  shapes.push_back({{32, 16}, 16, 10, 18, "even size, two inputs", 0});
  shapes.push_back({{16}, 16, 1, 1, "one pixel", 0});
  shapes.push_back({{16}, 48, 2, 9, "smaller than a tile", 0});
  return shapes;
}

std::vector<float> Random(size_t n, std::mt19937& rng, float scale) {
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

// Index of (channel, h, w) in a layout of `block` channels.
int64_t At(int64_t channel, int64_t h, int64_t w, int64_t height, int64_t width, int block) {
  return ((channel / block * height + h) * width + w) * block + channel % block;
}

std::vector<VectorIsa> PathsOfThisCpu(int block) {
  std::vector<VectorIsa> paths;
  for (const VectorIsa isa : {VectorIsa::kPortable, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
    if (CpuRuns(isa) && block % VectorLanes(isa) == 0) paths.push_back(isa);
  }
  return paths;
}

void CheckShape(const Shape& s, int block, int stride) {
  std::mt19937 rng(7);
  int64_t in_channels = 0;
  for (const int64_t c : s.inputs) in_channels += c;
  const int64_t plane = s.height * s.width;
  const int64_t oh = (s.height - 1) / stride + 1, ow = (s.width - 1) / stride + 1, out_plane = oh * ow;
  // Weights and activations of the magnitudes of the folded network (|w| ~ 0.05, |x| ~ 1).
  const std::vector<float> weight = Random(s.out * in_channels * 9, rng, 0.05f), bias = Random(s.out, rng, 0.5f);
  std::vector<std::vector<float>> inputs;
  for (const int64_t c : s.inputs) inputs.push_back(Random(c * plane, rng, 1.f));
  const std::vector<float> residual = Random(s.out * out_plane, rng, 1.f);
  const auto input_value = [&](int64_t channel, int64_t h, int64_t w) -> double {
    for (size_t i = 0; i < s.inputs.size(); ++i) {
      if (channel < s.inputs[i]) return inputs[i][At(channel, h, w, s.height, s.width, block)];
      channel -= s.inputs[i];
    }
    throw std::logic_error("channel");
  };
  // Sampled outputs: the first and last two rows and columns (padding, partial tiles) and random
  // positions elsewhere, each with a random output channel.
  struct Sample {
    int64_t k, h, w;
  };
  std::vector<Sample> samples;
  std::uniform_int_distribution<int64_t> k_of(0, s.out - 1), h_of(0, oh - 1), w_of(0, ow - 1);
  for (int64_t h = 0; h < oh; ++h) {
    for (const int64_t w : {int64_t{0}, int64_t{1}, ow - 2, ow - 1}) {
      if (w >= 0 && w < ow) samples.push_back({k_of(rng), h, w});
    }
  }
  for (int64_t w = 0; w < ow; ++w) {
    for (const int64_t h : {int64_t{0}, int64_t{1}, oh - 2, oh - 1}) {
      if (h >= 0 && h < oh) samples.push_back({k_of(rng), h, w});
    }
  }
  for (int i = 0; i < 3000; ++i) samples.push_back({k_of(rng), h_of(rng), w_of(rng)});

  // Each sample's exact value (double) and the summed magnitudes of its terms, without the
  // residual.
  std::vector<double> exact_of(samples.size()), magnitude_of(samples.size());
  for (size_t n = 0; n < samples.size(); ++n) {
    const Sample& p = samples[n];
    double exact = bias[p.k], magnitude = std::fabs(bias[p.k]);
    for (int64_t c = 0; c < in_channels; ++c) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          const int64_t h = p.h * stride + i - 1, w = p.w * stride + j - 1;
          if (h < 0 || h >= s.height || w < 0 || w >= s.width) continue;
          const double term = weight[((p.k * in_channels + c) * 3 + i) * 3 + j] * input_value(c, h, w);
          exact += term;
          magnitude += std::fabs(term);
        }
      }
    }
    exact_of[n] = exact;
    magnitude_of[n] = magnitude;
  }

  std::vector<const float*> pointers;
  for (const auto& x : inputs) pointers.push_back(x.data());
  // The tiles, each with its weights transformed or (stride 1) its kernels kept.
  struct Form {
    int tile;
    WinogradWeights kept;
  };
  constexpr WinogradWeights kTransformed = WinogradWeights::kTransformed, kKernels = WinogradWeights::kKernels;
  const std::vector<Form> forms = stride == 2 ? std::vector<Form>{{4, kTransformed}}
                                             : std::vector<Form>{{4, kTransformed}, {6, kTransformed},
                                                                 {4, kKernels}, {6, kKernels}};
  for (const auto [tile, kept] : forms) {
    for (const VectorIsa isa : PathsOfThisCpu(block)) {
      for (const bool with_residual : {false, true}) {
        const std::string algorithm =
            (stride == 2 ? "F4 s2" : "F" + std::to_string(tile)) + (kept == kKernels ? " kept" : "");
        SCOPED_TRACE(std::string(s.name) + ", " + algorithm + ", " + VectorIsaName(isa) + ", block " +
                     std::to_string(block) + (with_residual ? ", residual + relu" : ""));
        WinogradConv conv(weight, bias, s.out, in_channels, s.height, s.width, block, isa, tile, stride, kept);
        std::vector<float> out(s.out * out_plane, NAN);
        conv.Run(pointers, s.inputs, with_residual ? residual.data() : nullptr, out.data(), with_residual);
        double worst = 0;
        for (size_t n = 0; n < samples.size(); ++n) {
          const Sample& p = samples[n];
          double exact = exact_of[n], magnitude = magnitude_of[n];
          if (with_residual) {
            const double r = residual[At(p.k, p.h, p.w, oh, ow, block)];
            exact = std::max(0.0, exact + r);
            magnitude += std::fabs(r);
          }
          const double got = out[At(p.k, p.h, p.w, oh, ow, block)];
          // In float32 the transforms' coefficients (F4: up to 8 x 5 in B, 8 in A; F6: 5.25 and
          // 4.25 in B, 32 in A) grow the rounding to a few 1e-6 of the summed magnitudes
          // (measured over these shapes: <= 2.7e-6 with F4, <= 3.9e-6 with F6).
          ASSERT_TRUE(std::isfinite(got)) << "k " << p.k << " at (" << p.h << ", " << p.w << ")";
          ASSERT_LE(std::fabs(got - exact), 1e-5 * magnitude)
              << "k " << p.k << " at (" << p.h << ", " << p.w << "): " << got << " != " << exact;
          worst = std::max(worst, std::fabs(got - exact) / magnitude);
        }
        std::printf("[ WINOGRAD ] %-24s %-10s %-8s block %2d: largest error %.2e of the summed magnitudes\n",
                    s.name, algorithm.c_str(), VectorIsaName(isa), block, worst);
      }
    }
  }
}

// The sanitizer build looks for memory errors, which the smaller shapes reach as well (the same
// code, edges, several inputs and channel slices included); the largest layers take it a minute
// (the release build runs them all).
bool TooLargeForTheSanitizer(const Shape& s) {
#if defined(__SANITIZE_ADDRESS__)
  int64_t in_channels = 0;
  for (const int64_t c : s.inputs) in_channels += c;
  return s.height * s.width > 96 * 320 || s.out * in_channels * s.height * s.width > (int64_t{1} << 27);
#else
  (void)s;
  return false;
#endif
}

TEST(Winograd, EveryLayerShapeMatchesTheDirectConvolutionOnEveryPath) {
  for (const Shape& s : Shapes()) {
    if (TooLargeForTheSanitizer(s)) continue;
    for (const int block : {8, 16}) CheckShape(s, block, 1);
  }
}

TEST(Winograd, EveryStrideTwoLayerShapeMatchesTheDirectConvolutionOnEveryPath) {
  for (const Shape& s : StrideTwoShapes()) {
    if (TooLargeForTheSanitizer(s)) continue;
    for (const int block : {8, 16}) CheckShape(s, block, 2);
  }
}

// A 1x1 convolution fused into the Winograd one (the heatmap head's 256 -> 3) against the same
// Winograd convolution stored, then that 1x1 in double. Four threads, so that a layer of one
// chunk, which is otherwise split by output channels among them, is seen too.
void CheckFusedPointwise(const Shape& s, int64_t heads, int block) {
  std::mt19937 rng(11);
  const int64_t in = s.inputs[0], plane = s.height * s.width;
  const std::vector<float> weight = Random(s.out * in * 9, rng, 0.05f), bias = Random(s.out, rng, 0.5f);
  const std::vector<float> head_weight = Random(heads * s.out, rng, 0.1f), head_bias = Random(heads, rng, 0.5f);
  const std::vector<float> input = Random(in * plane, rng, 1.f);
  const ThreadScope threads(4);
  for (const int tile : {4, 6}) {
    for (const VectorIsa isa : PathsOfThisCpu(block)) {
      SCOPED_TRACE(std::string(s.name) + ", F" + std::to_string(tile) + ", " + VectorIsaName(isa) + ", block " +
                   std::to_string(block) + ", " + std::to_string(heads) + " channels fused");
      WinogradConv conv(weight, bias, s.out, in, s.height, s.width, block, isa, tile);
      std::vector<float> hidden(s.out * plane);
      conv.Run({input.data()}, {in}, nullptr, hidden.data(), true);
      conv.FusePointwise(head_weight, head_bias, heads);
      std::vector<float> fused(block * plane, NAN);
      conv.Run({input.data()}, {in}, nullptr, fused.data(), true);
      double worst = 0;
      for (int64_t h = 0; h < s.height; ++h) {
        for (int64_t w = 0; w < s.width; ++w) {
          for (int64_t q = 0; q < block; ++q) {
            const double got = fused[At(q, h, w, s.height, s.width, block)];
            if (q >= heads) {
              ASSERT_EQ(got, 0.0) << "padding channel " << q << " at (" << h << ", " << w << ")";
              continue;
            }
            double want = head_bias[q], magnitude = std::fabs(head_bias[q]);
            for (int64_t k = 0; k < s.out; ++k) {
              const double term = head_weight[q * s.out + k] * hidden[At(k, h, w, s.height, s.width, block)];
              want += term;
              magnitude += std::fabs(term);
            }
            ASSERT_LE(std::fabs(got - want), 1e-6 * magnitude + 1e-7)
                << "channel " << q << " at (" << h << ", " << w << "): " << got << " != " << want;
            worst = std::max(worst, std::fabs(got - want) / (magnitude + 1e-30));
          }
        }
      }
      std::printf("[ WINOGRAD ] %-24s F%d %-8s block %2d, %2d fused: largest error %.2e of the summed magnitudes\n",
                  s.name, tile, VectorIsaName(isa), block, static_cast<int>(heads), worst);
    }
  }
}

TEST(Winograd, AFusedPointwiseConvolutionMatchesItsOwnStep) {
  const std::vector<Shape> shapes = {{{64}, 256, 96, 320, "the heatmap head", 1},
                                     {{16}, 32, 13, 37, "odd size", 0},
                                     {{16}, 64, 5, 6, "one chunk", 0}};
  for (const Shape& s : shapes) {
#if defined(__SANITIZE_ADDRESS__)
    if (s.height * s.width > 32 * 32) continue;  // as above: the small shapes reach the same code
#endif
    for (const int block : {8, 16}) {
      for (const int64_t heads : {int64_t{3}, int64_t{block}}) CheckFusedPointwise(s, heads, block);
    }
  }
}

// What each form of the weights holds (the kept kernels are what frees backbone level 5's
// memory): every point's weights, or the 3x3 kernels alone.
TEST(Winograd, KeptKernelsHoldAQuarterOfF4sWeights) {
  const std::vector<float> w(32 * 16 * 9), b(32);
  const size_t kernels = w.size() * sizeof(float);
  EXPECT_EQ(WinogradConv(w, b, 32, 16, 8, 8, 8, VectorIsa::kPortable, 4).weight_bytes(), 4 * kernels);
  EXPECT_EQ(WinogradConv(w, b, 32, 16, 8, 8, 8, VectorIsa::kPortable, 6).weight_bytes(), 64 * kernels / 9);
  for (const int tile : {4, 6}) {
    EXPECT_EQ(WinogradConv(w, b, 32, 16, 8, 8, 8, VectorIsa::kPortable, tile, 1, WinogradWeights::kKernels)
                  .weight_bytes(),
              kernels);
  }
}

TEST(Winograd, ShapesItCannotRunAreRefused) {
  const std::vector<float> w(16 * 24 * 9), b(16);
  EXPECT_THROW(WinogradConv(w, b, 16, 24, 8, 8, 8, VectorIsa::kPortable), std::invalid_argument);  // 24 channels
  const std::vector<float> w16(16 * 16 * 9);
  EXPECT_THROW(WinogradConv(w16, b, 16, 16, 8, 8, 4, VectorIsa::kPortable), std::invalid_argument);  // layout
  EXPECT_THROW(WinogradConv(w16, b, 16, 16, 8, 8, 8, VectorIsa::kAvx512), std::invalid_argument);  // 8 < 16 lanes
  EXPECT_THROW(WinogradConv(w, b, 16, 16, 8, 8, 8, VectorIsa::kPortable), std::invalid_argument);  // weights' size
  EXPECT_THROW(WinogradConv(w16, b, 16, 16, 8, 8, 8, VectorIsa::kPortable, 5), std::invalid_argument);  // tile
  EXPECT_THROW(WinogradConv(w16, b, 16, 16, 8, 8, 8, VectorIsa::kPortable, 4, 3), std::invalid_argument);  // stride
  EXPECT_THROW(WinogradConv(w16, b, 16, 16, 8, 8, 8, VectorIsa::kPortable, 6, 2), std::invalid_argument);  // F6 s2
  EXPECT_THROW(WinogradConv(w16, b, 16, 16, 8, 8, 8, VectorIsa::kPortable, 4, 2, WinogradWeights::kKernels),
               std::invalid_argument);  // kernels kept at stride 2
  WinogradConv conv(w16, b, 16, 16, 8, 8, 8, VectorIsa::kPortable);
  EXPECT_THROW(conv.FusePointwise(std::vector<float>(9 * 16), std::vector<float>(9), 9), std::invalid_argument);
  EXPECT_THROW(conv.FusePointwise(std::vector<float>(3 * 15), std::vector<float>(3), 3), std::invalid_argument);
  if (!CpuRuns(VectorIsa::kAvx512)) {
    EXPECT_THROW(WinogradConv(w16, b, 16, 16, 8, 8, 16, VectorIsa::kAvx512), std::invalid_argument);
  }
}

}  // namespace
}  // namespace monolss::detect
