#include "monolss/nn/detect/internal/stem_conv.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "monolss/nn/detect/internal/stem_rows.h"
#include "monolss/nn/detect/internal/vector_isa.h"

namespace monolss::detect {
namespace {

// Output rows per item of work: each thread's rows in bands, so that the input rows that
// neighbouring output rows share stay in its cache.
constexpr int64_t kBandRows = 8;

}  // namespace

bool StemConvRuns(int64_t in_channels, int64_t out_channels, int64_t kernel, int64_t stride, int64_t padding,
                  int64_t input_block) {
  const bool plain = input_block == 1 && in_channels >= 1 && in_channels <= 4 &&
                     (kernel == 3 || kernel == 5 || kernel == 7);
  const bool blocked =
      (input_block == 8 || input_block == 16) && in_channels > 0 && in_channels % input_block == 0 && kernel == 3;
  return (plain || blocked) && out_channels > 0 && out_channels % 16 == 0 && stride == 1 && padding == kernel / 2;
}

StemConv::StemConv(const std::vector<float>& weight, const std::vector<float>& bias, int64_t out_channels,
                   int64_t in_channels, int kernel, int64_t height, int64_t width, int block, VectorIsa isa,
                   int input_block)
    : out_channels_(out_channels),
      in_channels_(in_channels),
      height_(height),
      width_(width),
      kernel_(kernel),
      block_(block),
      input_block_(input_block),
      isa_(isa),
      bias_(bias) {
  if (!StemConvRuns(in_channels, out_channels, kernel, 1, kernel / 2, input_block) || (block != 8 && block != 16) ||
      block % VectorLanes(isa) != 0 || height < 1 || width < 1) {
    throw std::invalid_argument("StemConv: unsupported shape or layout");
  }
  if (!CpuRuns(isa)) throw std::invalid_argument(std::string("StemConv: this CPU has no ") + VectorIsaName(isa));
  const int64_t taps = int64_t{kernel} * kernel;
  if (weight.size() != static_cast<size_t>(out_channels * in_channels * taps) ||
      bias.size() != static_cast<size_t>(out_channels)) {
    throw std::invalid_argument("StemConv: weights of the wrong size");
  }
  weights_.resize(weight.size());
  for (int64_t o = 0; o < out_channels; ++o) {
    for (int64_t c = 0; c < in_channels; ++c) {
      for (int64_t t = 0; t < taps; ++t) weights_[(c * taps + t) * out_channels + o] = weight[(o * in_channels + c) * taps + t];
    }
  }
}

void StemConv::Run(const float* input, float* out, bool relu) const {
  void (*kernel)(const StemRows&) = ForVectorIsa(isa_, RunStemRowsPortable, RunStemRowsAvx2, RunStemRowsAvx512);
  StemRows base{};
  base.input = input, base.input_block = input_block_, base.in_channels = in_channels_;
  base.height = height_, base.width = width_;
  base.kernel = kernel_, base.weights = weights_.data(), base.bias = bias_.data();
  base.out_channels = out_channels_, base.out = out, base.block = block_, base.relu = relu;
  const int64_t bands = (height_ + kBandRows - 1) / kBandRows;
#pragma omp parallel for schedule(static)
  for (int64_t band = 0; band < bands; ++band) {
    StemRows rows = base;
    rows.first_row = band * kBandRows;
    rows.num_rows = std::min(kBandRows, height_ - rows.first_row);
    kernel(rows);
  }
}

}  // namespace monolss::detect
