#include "monolss/nn/train/internal/losses.h"

namespace monolss::train {
namespace {

// (B,C,H,W) at flat indices (B,K) -> (B,K,C), then the masked rows (M,C).
torch::Tensor GatherMasked(const torch::Tensor& map, const torch::Tensor& inds, const torch::Tensor& keep) {
  const int64_t b = map.size(0), c = map.size(1);
  const torch::Tensor flat = map.permute({0, 2, 3, 1}).reshape({b, -1, c});
  const torch::Tensor gathered = flat.gather(1, inds.unsqueeze(2).expand({b, inds.size(1), c}));
  return gathered.reshape({-1, c}).index_select(0, keep);
}

torch::Tensor Masked(const torch::Tensor& t, const torch::Tensor& keep) {
  return t.reshape({t.size(0) * t.size(1), -1}).index_select(0, keep);
}

torch::Tensor L1(const torch::Tensor& a, const torch::Tensor& b) {
  return torch::l1_loss(a, b, at::Reduction::Mean);
}

}  // namespace

const char* LossTermName(LossTerm term) {
  static const char* kNames[kNumLossTerms] = {"seg", "size2d", "offset2d", "offset3d",
                                              "size3d", "heading", "depth"};
  return kNames[static_cast<int>(term)];
}

torch::Tensor LossTerms::Weighted(const std::array<double, kNumLossTerms>& weights) const {
  torch::Tensor total = torch::zeros({1});
  for (int k = 0; k < kNumLossTerms; ++k) total = total + weights[k] * terms[k];
  return total.squeeze(0);
}

torch::Tensor FocalLossCornerNet(const torch::Tensor& input, const torch::Tensor& target) {
  const torch::Tensor pos = target.eq(1).to(input.dtype());
  const torch::Tensor neg = target.lt(1).to(input.dtype());
  const torch::Tensor neg_weights = (1 - target).pow(4);
  const torch::Tensor pos_loss = (input.log() * (1 - input).pow(2) * pos).sum();
  const torch::Tensor neg_loss = ((1 - input).log() * input.pow(2) * neg * neg_weights).sum();
  const torch::Tensor num_pos = pos.sum();
  if (num_pos.item<double>() == 0) return -neg_loss;
  return -(pos_loss + neg_loss) / num_pos;
}

torch::Tensor LaplacianDepthLoss(const torch::Tensor& depth, const torch::Tensor& target,
                                 const torch::Tensor& log_variance) {
  return 1.4142 * (-0.5 * log_variance).exp() * (depth - target).abs() + 0.5 * log_variance;
}

LossTerms ComputeLosses(const TrainOutputs& out, const TrainBatch& batch, const LossOptions& options,
                        const torch::Tensor& exponential) {
  LossTerms l;
  const torch::Tensor heat = torch::clamp(out.dense.heatmap_logits.sigmoid(), 1e-4, 1 - 1e-4);
  l.terms[static_cast<int>(LossTerm::kSeg)] = FocalLossCornerNet(heat, batch.heatmap);
  if (!out.has_rois) {  // the official code: 0 for every box term
    for (int k = 1; k < kNumLossTerms; ++k) l.terms[k] = torch::zeros({});
    return l;
  }
  const torch::Tensor keep = batch.mask_2d.reshape({-1}).to(torch::kBool).nonzero().squeeze(1);
  l.terms[static_cast<int>(LossTerm::kSize2d)] =
      L1(GatherMasked(out.dense.size_2d, batch.indices, keep), Masked(batch.size_2d, keep));
  l.terms[static_cast<int>(LossTerm::kOffset2d)] =
      L1(GatherMasked(out.dense.offset_2d, batch.indices, keep), Masked(batch.offset_2d, keep));

  const RoiOutputs& r = out.rois;
  const int64_t m = keep.size(0);
  const torch::Tensor depth_target = Masked(batch.vis_depth, keep).view({m, 7, 7});
  const torch::Tensor per_sample = LaplacianDepthLoss(r.vis_depth, depth_target, r.heads.vis_depth_uncer.squeeze(1));
  torch::Tensor depth;
  if (options.lss) {
    const torch::Tensor mask = LssMask(r.heads.attention.reshape({m, 49}), options.lss_options, exponential);
    depth = (per_sample * mask.view({m, 7, 7})).mean() * 10;
  } else {
    depth = per_sample.mean();
  }
  l.terms[static_cast<int>(LossTerm::kDepth)] = depth * 10;
  l.terms[static_cast<int>(LossTerm::kOffset3d)] = L1(r.heads.offset_3d, Masked(batch.offset_3d, keep));
  l.terms[static_cast<int>(LossTerm::kSize3d)] = L1(r.heads.size_3d, Masked(batch.size_3d, keep));

  const torch::Tensor bins = Masked(batch.heading_bin, keep).view({m});
  const torch::Tensor cls_loss = torch::cross_entropy_loss(r.heads.heading.slice(1, 0, 12), bins);
  const torch::Tensor one_hot = torch::zeros({m, 12}).scatter_(1, bins.view({m, 1}), 1.0);
  const torch::Tensor residual = (r.heads.heading.slice(1, 12, 24) * one_hot).sum(1);
  l.terms[static_cast<int>(LossTerm::kHeading)] =
      cls_loss + L1(residual, Masked(batch.heading_res, keep).view({m}));
  return l;
}

}  // namespace monolss::train
