#include "monolss/nn/detect/internal/peaks.h"

#include <algorithm>
#include <cmath>

namespace monolss::detect {

namespace {

// The top k of one class's NMS-kept scores in the order (score descending, cell ascending).
// The kept scores are the local maxima's (all >= 1e-4) and 0 elsewhere, so the local maxima
// are ranked alone and the 0 cells follow by cell where fewer than k are maxima: the same
// peaks as ranking every cell, without sorting the 30720 cells of a class.
void TopOfClass(const float* heat, int cls, int64_t height, int64_t width, int64_t k, std::vector<Peak>* out) {
  // Each cell's 3x3 maximum, rows and columns clamped at the edges (where they repeat a cell of
  // the neighbourhood, which changes no maximum): the maximum of three columns' maxima. Rows in
  // parallel; the columns between the first and the last without clamping, which vectorises.
  std::vector<float> kept(height * width);
#pragma omp parallel for schedule(static) if (height * width >= 8192)
  for (int64_t y = 0; y < height; ++y) {
    const float* up = heat + std::max<int64_t>(y - 1, 0) * width;
    const float* row = heat + y * width;
    const float* down = heat + std::min(y + 1, height - 1) * width;
    const auto column = [&](int64_t x) { return std::max(std::max(up[x], row[x]), down[x]); };
    float* to = kept.data() + y * width;
    const auto keep = [&](int64_t x, float best) { to[x] = best == row[x] ? row[x] : 0.f; };  // NaN: never
    keep(0, std::max(column(0), column(std::min<int64_t>(1, width - 1))));
    for (int64_t x = 1; x + 1 < width; ++x) keep(x, std::max(std::max(column(x - 1), column(x)), column(x + 1)));
    if (width > 1) keep(width - 1, std::max(column(width - 2), column(width - 1)));
  }
  std::vector<std::pair<float, int64_t>> maxima;
  for (int64_t cell = 0; cell < height * width; ++cell) {
    if (kept[cell] != 0.f) maxima.emplace_back(kept[cell], cell);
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
    if (kept[cell] == 0.f) add(0.f, cell), --missing;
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
