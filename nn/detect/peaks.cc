#include "monolss/nn/detect/internal/peaks.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace monolss::detect {

std::vector<Peak> TopKPeaks(const float* logits, int classes, int64_t height, int64_t width, int k) {
  const int64_t plane = height * width;
  std::vector<float> heat(classes * plane);
  for (int64_t i = 0; i < classes * plane; ++i) {
    const float s = 1.f / (1.f + std::exp(-logits[i]));
    heat[i] = std::min(std::max(s, 1e-4f), 1.f - 1e-4f);
  }
  std::vector<Peak> candidates;  // the top k of each class, class-major
  for (int c = 0; c < classes; ++c) {
    const float* h = heat.data() + c * plane;
    std::vector<float> kept(plane);
    for (int64_t y = 0; y < height; ++y) {
      for (int64_t x = 0; x < width; ++x) {
        float best = h[y * width + x];
        for (int64_t yy = std::max<int64_t>(y - 1, 0); yy <= std::min(y + 1, height - 1); ++yy) {
          for (int64_t xx = std::max<int64_t>(x - 1, 0); xx <= std::min(x + 1, width - 1); ++xx) {
            best = std::max(best, h[yy * width + xx]);
          }
        }
        kept[y * width + x] = best == h[y * width + x] ? h[y * width + x] : 0.f;
      }
    }
    std::vector<int64_t> order(plane);
    std::iota(order.begin(), order.end(), 0);
    const int64_t take = std::min<int64_t>(k, plane);
    std::partial_sort(order.begin(), order.begin() + take, order.end(), [&](int64_t a, int64_t b) {
      return kept[a] > kept[b] || (kept[a] == kept[b] && a < b);
    });
    for (int64_t j = 0; j < take; ++j) {
      Peak p;
      p.score = kept[order[j]];
      p.cell = order[j];
      p.cls = c;
      p.x = static_cast<float>(order[j] % width);
      p.y = static_cast<float>(order[j] / width);
      candidates.push_back(p);
    }
  }
  // Overall: stable in the class-major order of the candidates for equal scores.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Peak& a, const Peak& b) { return a.score > b.score; });
  candidates.resize(std::min<size_t>(k, candidates.size()));
  return candidates;
}

}  // namespace monolss::detect
