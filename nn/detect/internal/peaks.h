// Internal: the heatmap peaks of the official test path (lib/helpers/decode_helper.py): sigmoid,
// clamp to [1e-4, 1 - 1e-4], 3x3 max-pool NMS, the top K per class, then the top K overall.
// Equal scores are ordered by cell index (then class), which makes the order deterministic;
// PyTorch leaves it unspecified.
#pragma once

#include <cstdint>
#include <vector>

namespace monolss::detect {

struct Peak {
  float score = 0;   // sigmoid heatmap after NMS
  int64_t cell = 0;  // y * width + x
  int cls = 0;       // 0 Pedestrian, 1 Car, 2 Cyclist
  float x = 0, y = 0;
};

// `logits`: (classes, height, width) of one image. Returns k peaks, best first.
std::vector<Peak> TopKPeaks(const float* logits, int classes, int64_t height, int64_t width, int k);

}  // namespace monolss::detect
