// Hierarchical Task Learning (GUPNet, as the official MonoLSS trainer uses it): each loss term's
// weight grows with the training progress once the terms it depends on have stopped falling.
// Torch-free; the state is saved in checkpoints so that a resumed run gets the same weights.
#pragma once

#include <array>
#include <vector>

namespace monolss::train {

inline constexpr int kHtlTerms = 7;  // seg, size2d, offset2d, offset3d, size3d, heading, depth
using TermValues = std::array<double, kHtlTerms>;

class HierarchicalTaskLearning {
 public:
  explicit HierarchicalTaskLearning(int stat_epochs = 5, int total_epochs = 140);

  // The official compute_weight(previous epoch's mean losses, epoch): seg, size2d and offset2d
  // weigh 1; the others 0 until `stat_epochs` epoch means are known, then
  // min((epoch - 5) / (T - 5), 1) ^ (1 - prod over parents of (1 - clamp(mean_diff / init_diff,
  // 0, 1))). The official code does not clamp at 1, so its weights can exceed 1 without bound;
  // ours stay in [time, 1].
  // Records `losses` for later epochs.
  TermValues ComputeWeights(const TermValues& losses, int epoch);

  // State, for checkpoints.
  std::vector<TermValues> past;
  bool has_init = false;
  TermValues init_diff{};

 private:
  int stat_epochs_, total_epochs_;
};

}  // namespace monolss::train
