#include "monolss/nn/detect/internal/roi_stage.h"

#include <algorithm>

#include "monolss/nn/detect/internal/heads.h"

namespace monolss::detect {

RoiTensors BuildRoiTensors(const float* feature, int64_t feature_height, int64_t feature_width,
                           const std::vector<RoiCandidate>& candidates, const ImageFrame& frame) {
  const FeatureShape shape{1, 64, feature_height, feature_width};
  const int64_t n = static_cast<int64_t>(candidates.size());
  const float height = static_cast<float>(shape.height), width = static_cast<float>(shape.width);
  RoiTensors t;
  t.boxes.resize(n * 5);
  for (int64_t i = 0; i < n; ++i) {
    const RoiCandidate& c = candidates[i];
    const float cx = static_cast<float>(c.cell % shape.width) + c.offset_2d[0];
    const float cy = static_cast<float>(c.cell / shape.width) + c.offset_2d[1];
    float* box = t.boxes.data() + i * 5;
    box[0] = 0;
    box[1] = cx - c.size_2d[0] / 2;
    box[2] = cy - c.size_2d[1] / 2;
    box[3] = cx + c.size_2d[0] / 2;
    box[4] = cy + c.size_2d[1] / 2;
  }
  constexpr int kPooled = 64;
  std::vector<float> pooled(n * kPooled * kRoiCells);
  RoiAlignForward<float>(feature, shape, t.boxes.data(), n, kRoiSize, pooled.data());

  t.features.assign(n * kRoiChannels * kRoiCells, 0.f);
  t.scale_depth.resize(n);
  for (int64_t i = 0; i < n; ++i) {
    const float* box = t.boxes.data() + i * 5;
    const auto& r = frame.coord_range;
    const float dx = r[2] - r[0], dy = r[3] - r[1];
    // The box in image pixels, then back-projected at depth 1 (project2rect).
    const float u1 = box[1] / width * dx + r[0], v1 = box[2] / height * dy + r[1];
    const float u2 = box[3] / width * dx + r[0], v2 = box[4] / height * dy + r[1];
    const auto& p = frame.p2;
    const float bx = p[3] / (-p[0]), by = p[7] / (-p[5]);
    const float x1 = (u1 - p[2]) / p[0] + bx, y1 = (v1 - p[6]) / p[5] + by;
    const float x2 = (u2 - p[2]) / p[0] + bx, y2 = (v2 - p[6]) / p[5] + by;
    float* f = t.features.data() + i * kRoiChannels * kRoiCells;
    std::copy_n(pooled.data() + i * kPooled * kRoiCells, kPooled * kRoiCells, f);
    for (int row = 0; row < kRoiSize; ++row) {
      for (int col = 0; col < kRoiSize; ++col) {
        f[64 * kRoiCells + row * kRoiSize + col] = x1 + col * (x2 - x1) / 6;
        f[65 * kRoiCells + row * kRoiSize + col] = y1 + row * (y2 - y1) / 6;
      }
    }
    std::fill_n(f + (66 + candidates[i].cls) * kRoiCells, kRoiCells, 1.f);
    t.scale_depth[i] = std::max((box[4] - box[2]) * 4, 1.f) / std::max(v2 - v1, 1.f);
  }
  return t;
}

}  // namespace monolss::detect
