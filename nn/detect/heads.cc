#include "monolss/nn/detect/internal/heads.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <oneapi/dnnl/dnnl.h>

namespace monolss::detect {
namespace {

constexpr int kHidden = 256;
// The RoI heads' Winograd: input channels padded to a multiple of 16, rows per stacked RoI (7 and
// a zero row), and the RoIs it is built for (the official top-k; a call may have any number).
constexpr int64_t kWinogradChannels = 80, kStackedRows = kRoiSize + 1, kBuiltRois = 50;

// C (m x n) = A (m x k) * B^T, B (n x k), all row-major.
void MultiplyTransposed(const float* a, const float* b, int64_t m, int64_t n, int64_t k, float* c) {
  if (m == 0) return;
  if (dnnl_sgemm('N', 'T', m, n, k, 1.f, a, k, b, k, 0.f, c, n) != dnnl_success) {
    throw std::runtime_error("oneDNN sgemm failed");
  }
}

// Appends a layer's weights and bias (rows) to a stacked matrix.
void Stack(const ConvLayer& layer, std::vector<float>* weight, std::vector<float>* bias) {
  weight->insert(weight->end(), layer.weight.begin(), layer.weight.end());
  bias->insert(bias->end(), layer.bias.begin(), layer.bias.end());
}

float Dot(const float* a, const float* b, int n) {
  float sum = 0;
  for (int i = 0; i < n; ++i) sum += a[i] * b[i];
  return sum;
}

}  // namespace

BoxHeads::BoxHeads(NetworkWeights& weights) {
  Stack(weights.Conv("offset_2d.0", "", kHidden, 64, 3, 1, true), &hidden_weight_, &hidden_bias_);
  Stack(weights.Conv("size_2d.0", "", kHidden, 64, 3, 1, true), &hidden_weight_, &hidden_bias_);
  offset_out_ = weights.Conv("offset_2d.2", "", 2, kHidden, 1, 1, true);
  size_out_ = weights.Conv("size_2d.2", "", 2, kHidden, 1, 1, true);
}

std::vector<BoxAtPeak> BoxHeads::At(const float* feature, int64_t height, int64_t width,
                                    const std::vector<int64_t>& cells) const {
  constexpr int kChannels = 64, kPatch = kChannels * 9;
  const int64_t n = static_cast<int64_t>(cells.size());
  std::vector<float> patches(n * kPatch, 0.f);  // (c, dy, dx), as the OIHW weights
  for (int64_t i = 0; i < n; ++i) {
    const int64_t y = cells[i] / width, x = cells[i] % width;
    for (int c = 0; c < kChannels; ++c) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (y + dy < 0 || y + dy >= height || x + dx < 0 || x + dx >= width) continue;
          patches[i * kPatch + c * 9 + (dy + 1) * 3 + dx + 1] = feature[(c * height + y + dy) * width + x + dx];
        }
      }
    }
  }
  std::vector<float> hidden(n * 2 * kHidden);
  MultiplyTransposed(patches.data(), hidden_weight_.data(), n, 2 * kHidden, kPatch, hidden.data());
  std::vector<BoxAtPeak> out(n);
  for (int64_t i = 0; i < n; ++i) {
    float* h = hidden.data() + i * 2 * kHidden;
    for (int j = 0; j < 2 * kHidden; ++j) h[j] = std::max(h[j] + hidden_bias_[j], 0.f);
    for (int o = 0; o < 2; ++o) {
      out[i].offset[o] = Dot(h, offset_out_.weight.data() + o * kHidden, kHidden) + offset_out_.bias[o];
      out[i].size[o] = Dot(h + kHidden, size_out_.weight.data() + o * kHidden, kHidden) + size_out_.bias[o];
    }
  }
  return out;
}

namespace {

// Head order in the stacked matrix: the three pooled heads, then the three per-cell maps.
const char* const kHeads[6] = {"offset_3d", "size_3d", "heading", "vis_depth", "vis_depth_uncer", "attention"};
constexpr int kOutputs[6] = {2, 3, 24, 1, 1, 1};

}  // namespace

RoiHeads::RoiHeads(NetworkWeights& weights, VectorIsa winograd) {
  for (int h = 0; h < 6; ++h) {
    const std::string name = kHeads[h];
    const bool pooled = h < 3;
    Stack(weights.Conv(name + ".0", pooled ? name + ".1" : "", kHidden, kRoiChannels, 3, 1, true),
          &hidden_weight_, &hidden_bias_);
    out_[h] = weights.Conv(name + (pooled ? ".4" : ".2"), "", kOutputs[h], kHidden, 1, 1, true);
  }
  if (winograd == VectorIsa::kPortable) return;
  // The input channels padded to 80 (a multiple of 16) with zero weights; the bias is added after.
  std::vector<float> padded(static_cast<size_t>(6 * kHidden) * kWinogradChannels * 9, 0.f);
  for (int64_t o = 0; o < 6 * kHidden; ++o) {
    std::copy_n(hidden_weight_.data() + o * kRoiChannels * 9, kRoiChannels * 9,
                padded.data() + o * kWinogradChannels * 9);
  }
  winograd_ = std::make_unique<WinogradConv>(padded, std::vector<float>(6 * kHidden, 0.f), 6 * kHidden,
                                             kWinogradChannels, kBuiltRois * kStackedRows, kRoiSize,
                                             VectorLanes(winograd), winograd);
  hidden_weight_ = {};
}

RoiHeads::HiddenLayout RoiHeads::HiddenBySgemm(const float* rois, int64_t n) const {
  constexpr int kColumns = kRoiChannels * 9, kStacked = 6 * kHidden;
  // im2col of each 7x7 RoI with zero padding 1: (n * 49 cells) x (69 * 9), every value written
  // (the buffer is reused).
  input_.resize(n * kRoiCells * kColumns);
#pragma omp parallel for schedule(static)
  for (int64_t r = 0; r < n; ++r) {
    for (int c = 0; c < kRoiChannels; ++c) {
      const float* plane = rois + (r * kRoiChannels + c) * kRoiCells;
      for (int y = 0; y < kRoiSize; ++y) {
        for (int x = 0; x < kRoiSize; ++x) {
          float* row = input_.data() + (r * kRoiCells + y * kRoiSize + x) * kColumns + c * 9;
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              const int yy = y + dy, xx = x + dx;
              const bool inside = yy >= 0 && yy < kRoiSize && xx >= 0 && xx < kRoiSize;
              row[(dy + 1) * 3 + dx + 1] = inside ? plane[yy * kRoiSize + xx] : 0.f;
            }
          }
        }
      }
    }
  }
  hidden_.resize(n * kRoiCells * kStacked);
  MultiplyTransposed(input_.data(), hidden_weight_.data(), n * kRoiCells, kStacked, kColumns, hidden_.data());
  return {kRoiCells * kStacked, kRoiSize * kStacked, kStacked, 0};
}

RoiHeads::HiddenLayout RoiHeads::HiddenByWinograd(const float* rois, int64_t n) const {
  // The RoIs one above the other in one image of the engine's blocked layout, each followed by a
  // zero row: the 3x3 conv's zero padding of every RoI.
  const int64_t block = VectorLanes(winograd_->isa()), rows = n * kStackedRows;
  const int64_t plane = rows * kRoiSize * block;  // one block of channels
  input_.assign(kWinogradChannels / block * plane, 0.f);
#pragma omp parallel for schedule(static)
  for (int64_t r = 0; r < n; ++r) {
    for (int c = 0; c < kRoiChannels; ++c) {
      const float* from = rois + (r * kRoiChannels + c) * kRoiCells;
      float* to = input_.data() + c / block * plane + r * kStackedRows * kRoiSize * block + c % block;
      for (int cell = 0; cell < kRoiCells; ++cell) to[cell * block] = from[cell];
    }
  }
  hidden_.resize(6 * kHidden / block * plane);
  winograd_->Run({input_.data()}, {kWinogradChannels}, nullptr, hidden_.data(), false, rows);
  return {kStackedRows * kRoiSize * block, kRoiSize * block, block, plane};
}

std::vector<RoiHeadOutputs> RoiHeads::Run(const float* rois, int64_t n) const {
  if (n == 0) return {};
  const HiddenLayout at = winograd_ ? HiddenByWinograd(rois, n) : HiddenBySgemm(rois, n);
  const int64_t run = std::min<int64_t>(at.block, kHidden);  // channels of a cell stored together
  std::vector<RoiHeadOutputs> out(n);
#pragma omp parallel for schedule(static)
  for (int64_t r = 0; r < n; ++r) {
    RoiHeadOutputs& o = out[r];
    float* const pooled_outputs[3] = {o.offset_3d.data(), o.size_3d.data(), o.heading.data()};
    float* const maps[3] = {o.vis_depth_raw.data(), o.vis_depth_uncer.data(), o.attention.data()};
    for (int h = 0; h < 6; ++h) {
      const ConvLayer& last = out_[h];
      const float* bias = hidden_bias_.data() + h * kHidden;
      std::array<float, kHidden> mean{}, activated;
      for (int cell = 0; cell < kRoiCells; ++cell) {
        const float* v = hidden_.data() + r * at.roi + cell / kRoiSize * at.row + cell % kRoiSize * at.block;
        for (int j = 0; j < kHidden; j += run) {
          const int64_t channel = h * kHidden + j;
          const float* values = v + channel / at.block * at.block_stride + channel % at.block;
          if (h < 3) {  // ReLU, summed for the average over the 49 cells
            for (int l = 0; l < run; ++l) mean[j + l] += std::max(values[l] + bias[j + l], 0.f);
          } else {  // LeakyReLU, for the 1x1 conv of this cell
            for (int l = 0; l < run; ++l) {
              activated[j + l] = std::max(values[l] + bias[j + l], 0.01f * (values[l] + bias[j + l]));
            }
          }
        }
        if (h >= 3) maps[h - 3][cell] = Dot(activated.data(), last.weight.data(), kHidden) + last.bias[0];
      }
      if (h < 3) {
        for (float& m : mean) m /= kRoiCells;
        for (int k = 0; k < kOutputs[h]; ++k) {
          pooled_outputs[h][k] = Dot(mean.data(), last.weight.data() + k * kHidden, kHidden) + last.bias[k];
        }
      }
    }
  }
  return out;
}

}  // namespace monolss::detect
