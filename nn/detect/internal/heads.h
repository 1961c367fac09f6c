// Internal: the network's heads that run per detection rather than per pixel, as matrix
// products (oneDNN's sgemm):
//   - BoxHeads: offset_2d and size_2d (3x3 conv 64->256, ReLU, 1x1 conv 256->2) evaluated only
//     at the heatmap peaks, on each peak's zero-padded 3x3 neighbourhood: the values the dense
//     maps would hold at those cells, for 2 x 9 GFLOP less at 1280x384;
//   - RoiHeads: the six 3D heads on the 69x7x7 RoI tensor: offset_3d, size_3d, heading (3x3 conv
//     69->256, BatchNorm, ReLU, average pool, 1x1 conv) and vis_depth, vis_depth_uncer,
//     attention (3x3 conv 69->256, LeakyReLU 0.01, 1x1 conv 256->1 per cell). Their six 3x3
//     convs are one: 69 -> 1536 channels, on the engine's Winograd F(4x4,3x3) where its kernels
//     run (the RoIs stacked into one image 7 wide, a zero row between them: 2.6x fewer
//     multiplications than the im2col product), else oneDNN's sgemm over im2col columns.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "monolss/nn/detect/internal/network_weights.h"
#include "monolss/nn/detect/internal/vector_isa.h"
#include "monolss/nn/detect/internal/winograd.h"

namespace monolss::detect {

inline constexpr int kRoiSize = 7, kRoiCells = kRoiSize * kRoiSize, kRoiChannels = 69;

struct BoxAtPeak {
  std::array<float, 2> offset{}, size{};  // feature pixels
};

class BoxHeads {
 public:
  explicit BoxHeads(NetworkWeights& weights);
  // `feature`: (64, height, width) of one image; `cells`: y * width + x.
  std::vector<BoxAtPeak> At(const float* feature, int64_t height, int64_t width,
                            const std::vector<int64_t>& cells) const;

 private:
  std::vector<float> hidden_weight_, hidden_bias_;  // both heads' 3x3 convs: 512 x 576
  ConvLayer offset_out_, size_out_;                 // the 1x1 convs
};

struct RoiHeadOutputs {
  std::array<float, 2> offset_3d{};
  std::array<float, 3> size_3d{};
  std::array<float, 24> heading{};
  std::array<float, kRoiCells> vis_depth_raw{}, vis_depth_uncer{}, attention{};
};

class RoiHeads {
 public:
  // `winograd`: the path of the engine's Winograd for the 3x3 convs (kPortable: the sgemm).
  RoiHeads(NetworkWeights& weights, VectorIsa winograd);
  // `rois`: (n, 69, 7, 7). On the calling thread's OpenMP threads. One call at a time (the
  // Detector serialises its calls): the scratch is kept.
  std::vector<RoiHeadOutputs> Run(const float* rois, int64_t n) const;

 private:
  // Where channel j of RoI r's cell (y, x) is among the hidden values of a call: blocks of
  // channels stored together, a cell's block after the previous cell's (so the column stride is
  // the block), the next block of channels block_stride further.
  struct HiddenLayout {
    int64_t roi, row;  // strides
    int64_t block, block_stride;
  };
  HiddenLayout HiddenBySgemm(const float* rois, int64_t n) const;
  HiddenLayout HiddenByWinograd(const float* rois, int64_t n) const;

  std::vector<float> hidden_weight_, hidden_bias_;  // the six 3x3 convs: 1536 x 621 (the sgemm's)
  std::array<ConvLayer, 6> out_;                    // their 1x1 convs
  std::unique_ptr<WinogradConv> winograd_;          // the six 3x3 convs as one (null: the sgemm)
  // The scratch of the last call (the conv's input: the im2col columns or the stacked RoIs; the
  // hidden values; ~20 MB at 50 RoIs): allocated and zeroed on every call it cost more than the
  // work on it.
  mutable std::vector<float> input_, hidden_;
};

}  // namespace monolss::detect
