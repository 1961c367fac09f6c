#include "monolss/nn/detect/internal/peaks.h"

#include <algorithm>
#include <cmath>

namespace monolss::detect {

namespace {

// The top k of one class's NMS-kept scores in the order (score descending, cell ascending).
// The kept scores are the local maxima's (all >= 1e-4) and 0 elsewhere, so the local maxima
// are ranked alone and the 0 cells follow by cell where fewer than k are maxima: the same
// peaks as ranking every cell, without sorting the 30720 cells of a class (the whole search
// took 0.62 ms per image before, on a Zen 5).
void TopOfClass(const float* heat, int cls, int64_t height, int64_t width, int64_t k, std::vector<Peak>* out) {
  const auto kept_at = [&](int64_t y, int64_t x) {  // its score if it is its 3x3 neighbourhood's maximum
    const float h = heat[y * width + x];
    if (std::isnan(h)) return 0.f;  // never a maximum (NaN neighbours are passed over)
    const int64_t y0 = std::max<int64_t>(y - 1, 0), y1 = std::min(y + 1, height - 1);
    const int64_t x0 = std::max<int64_t>(x - 1, 0), x1 = std::min(x + 1, width - 1);
    for (int64_t yy = y0; yy <= y1; ++yy) {
      for (int64_t xx = x0; xx <= x1; ++xx) {
        if (heat[yy * width + xx] > h) return 0.f;
      }
    }
    return h;
  };
  std::vector<std::pair<float, int64_t>> maxima;
  for (int64_t y = 0; y < height; ++y) {
    for (int64_t x = 0; x < width; ++x) {
      const float kept = kept_at(y, x);
      if (kept != 0.f) maxima.emplace_back(kept, y * width + x);
    }
  }
  const auto better = [](const std::pair<float, int64_t>& a, const std::pair<float, int64_t>& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  };
  const int64_t ranked = std::min<int64_t>(k, static_cast<int64_t>(maxima.size()));
  std::partial_sort(maxima.begin(), maxima.begin() + ranked, maxima.end(), better);
  maxima.resize(ranked);
  const auto add = [&](float score, int64_t cell) {
    Peak p;
    p.score = score;
    p.cell = cell;
    p.cls = cls;
    p.x = static_cast<float>(cell % width);
    p.y = static_cast<float>(cell / width);
    out->push_back(p);
  };
  for (const auto& [score, cell] : maxima) add(score, cell);
  int64_t missing = std::min(k, height * width) - ranked;  // the first 0 cells
  for (int64_t cell = 0; missing > 0; ++cell) {
    if (kept_at(cell / width, cell % width) == 0.f) add(0.f, cell), --missing;
  }
}

}  // namespace

std::vector<Peak> TopKPeaks(const float* logits, int classes, int64_t height, int64_t width, int k) {
  const int64_t plane = height * width, n = classes * plane;
  std::vector<float> heat(n);
#pragma omp parallel for schedule(static) if (n >= 8192)
  for (int64_t i = 0; i < n; ++i) {
    const float s = 1.f / (1.f + std::exp(-logits[i]));
    heat[i] = std::min(std::max(s, 1e-4f), 1.f - 1e-4f);
  }
  std::vector<Peak> candidates;  // the top k of each class, class-major
  for (int c = 0; c < classes; ++c) TopOfClass(heat.data() + c * plane, c, height, width, k, &candidates);
  // Overall: stable in the class-major order of the candidates for equal scores.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Peak& a, const Peak& b) { return a.score > b.score; });
  candidates.resize(std::min<size_t>(k, candidates.size()));
  return candidates;
}

}  // namespace monolss::detect
