// Internal (torch): the official MonoLSS losses (lib/losses/loss_function.py, LSS_Loss):
// CornerNet focal loss on the heatmap, L1 on the 2D size/offset at the ground-truth cells and on
// the 3D offset and size residual, multi-bin heading (cross-entropy + L1 residual of the true
// bin), and the per-sample Laplacian aleatoric depth loss, with or without LSS.
#pragma once

#include <array>
#include <string>

#include <torch/torch.h>

#include "monolss/nn/train/internal/lss.h"
#include "monolss/nn/train/internal/train_batch.h"

namespace monolss::train {

// The loss terms in the official trainer's order (the HTL weights use the same order).
inline constexpr int kNumLossTerms = 7;
enum class LossTerm { kSeg, kSize2d, kOffset2d, kOffset3d, kSize3d, kHeading, kDepth };
const char* LossTermName(LossTerm term);  // "seg", "size2d", ... as in the official stat keys

struct LossTerms {
  std::array<torch::Tensor, kNumLossTerms> terms;  // 0-dim, unweighted
  const torch::Tensor& operator[](LossTerm t) const { return terms[static_cast<int>(t)]; }
  // sum_k weight_k * term_k, in the term order above.
  torch::Tensor Weighted(const std::array<double, kNumLossTerms>& weights) const;
};

struct LossOptions {
  bool lss = false;  // the depth loss through the LSS mask (after the warm-up)
  LssOptions lss_options;
};

// `exponential`: the LSS Gumbel draw (see LssMask), undefined to sample one.
LossTerms ComputeLosses(const TrainOutputs& outputs, const TrainBatch& batch,
                        const LossOptions& options, const torch::Tensor& exponential = {});

torch::Tensor FocalLossCornerNet(const torch::Tensor& probabilities, const torch::Tensor& target);
torch::Tensor LaplacianDepthLoss(const torch::Tensor& depth, const torch::Tensor& target,
                                 const torch::Tensor& log_variance);  // per element

}  // namespace monolss::train
