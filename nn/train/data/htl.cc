#include "monolss/nn/train/data/htl.h"

#include <algorithm>
#include <cmath>

namespace monolss::train {
namespace {

// Parents of each term (official loss_graph): 3D terms depend on the 2D size and offset, depth
// also on the 3D size.
enum { kSeg, kSize2d, kOffset2d, kOffset3d, kSize3d, kHeading, kDepth };
const std::vector<int>& Parents(int term) {
  static const std::vector<int> kNone, k2d = {kSize2d, kOffset2d}, kDepthParents = {kSize2d, kSize3d, kOffset2d};
  if (term == kOffset3d || term == kSize3d || term == kHeading) return k2d;
  if (term == kDepth) return kDepthParents;
  return kNone;
}

}  // namespace

HierarchicalTaskLearning::HierarchicalTaskLearning(int stat_epochs, int total_epochs)
    : stat_epochs_(stat_epochs), total_epochs_(total_epochs) {}

TermValues HierarchicalTaskLearning::ComputeWeights(const TermValues& losses, int epoch) {
  TermValues w{};
  for (int t = 0; t < kHtlTerms; ++t) w[t] = Parents(t).empty() ? 1.0 : 0.0;
  if (static_cast<int>(past.size()) == stat_epochs_) {
    TermValues mean_diff{};
    const int pairs = stat_epochs_ - 2;
    for (int t = 0; t < kHtlTerms; ++t) {
      for (int i = 0; i < pairs; ++i) mean_diff[t] += past[i][t] - past[i + 2][t];
      mean_diff[t] /= pairs;
    }
    if (!has_init) {
      init_diff = mean_diff;
      has_init = true;
    }
    const double time = std::min(static_cast<double>(epoch - 5) / (total_epochs_ - 5), 1.0);
    for (int t = 0; t < kHtlTerms; ++t) {
      if (Parents(t).empty()) continue;
      double control = 1.0;
      for (int p : Parents(t)) {
        double ratio = mean_diff[p] / init_diff[p];
        // The official code has NaN here when a parent's first drop was 0; we treat that parent
        // as still learning (factor 1).
        if (!std::isfinite(ratio)) ratio = 0;
        // Clamped at 0 (not in the official code): a parent whose loss falls faster than at the
        // start would make the factor negative and, multiplied with another, the exponent
        // negative, i.e. weights of 1e15 and NaN within an epoch on small datasets.
        control *= 1 - std::min(std::max(ratio, 0.0), 1.0);
      }
      w[t] = std::pow(time, 1 - control);
    }
    past.erase(past.begin());
  }
  past.push_back(losses);
  return w;
}

}  // namespace monolss::train
