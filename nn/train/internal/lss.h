// Internal (torch): Learnable Sample Selection (lib/losses/loss_function.py, gumbel_softmax_topk
// with hard=True, soft_=True): which of each RoI's 49 samples learn depth.
#pragma once

#include <torch/torch.h>

namespace monolss::train {

enum class LssVariant {
  // The official code: Gumbel-softmax (tau 1) over the 49 logits, sort, the largest ratio
  // between neighbours; if it exceeds the ratio threshold, keep the cells >= the lower value of
  // that gap (one cell below the gap too), else keep all; kept cells carry their soft values.
  kOfficial,
  // The paper's description as we read it: the same divider, but exactly the cells above the
  // gap are kept, with weight 1 (a hard top-k whose k the divider picks).
  kPaper,
};

struct LssOptions {
  LssVariant variant = LssVariant::kOfficial;
  double tau = 1.0;
  double ratio_threshold = 1000.0;
};

// logits (N,49). `exponential` (N,49): an Exp(1) sample (the Gumbel noise is -log of it); when
// undefined, one is drawn from LibTorch's default generator. Returns the mask (N,49): its value
// is the selection, its gradient that of the soft probabilities (straight-through).
torch::Tensor LssMask(const torch::Tensor& logits, const LssOptions& options,
                      const torch::Tensor& exponential = {});

}  // namespace monolss::train
