// Internal: the RoI tensor of the official get_roi_feat for each detection candidate: its 2D
// box (cell + offset -/+ size / 2, feature pixels), RoIAlign 7x7 of the neck feature, the
// camera's X and Y maps at depth 1 over the box (through the image's coordinate range and P2),
// and the one-hot class: 64 + 2 + 3 = 69 channels of 7x7. Also scale_depth, the factor that
// turns the vis_depth head into metres.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "monolss/nn/detect/roi_align.h"

namespace monolss::detect {

// The camera and crop of the image.
struct ImageFrame {
  std::array<float, 12> p2{};           // P2, 3x4 row-major (float32, as the official code)
  std::array<float, 4> coord_range{};  // x0, y0, x1, y1: the input crop in image pixels
};

struct RoiCandidate {
  int64_t cell = 0;    // y * width + x of the peak
  int cls = 0;
  std::array<float, 2> offset_2d{}, size_2d{};  // the 2D-box heads at the cell
};

struct RoiTensors {
  std::vector<float> boxes;        // (n, 5) [0, x1, y1, x2, y2], as RoIAlign takes them
  std::vector<float> features;     // (n, 69, 7, 7)
  std::vector<float> scale_depth;  // (n)
};

// `feature`: (64, height, width) of one image.
RoiTensors BuildRoiTensors(const float* feature, int64_t height, int64_t width,
                           const std::vector<RoiCandidate>& candidates, const ImageFrame& frame);

}  // namespace monolss::detect
