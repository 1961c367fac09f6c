// Internal (torch): a collated batch of training frames (the official default collate) and the
// network's train-mode forward pass on it (RoIs at the ground-truth cells with mask_2d).
#pragma once

#include <vector>

#include <torch/torch.h>

#include "monolss/nn/train/internal/decode.h"
#include "monolss/nn/train/internal/monolss_net.h"
#include "monolss/nn/train/data/train_frame.h"

namespace monolss::train {

struct TrainBatch {
  torch::Tensor input;         // (B,3,H,W) float
  torch::Tensor calibs;        // (B,3,4) float
  torch::Tensor coord_ranges;  // (B,2,2) float
  // Targets, as the official dataset names them: (B,K,...) per slot, heatmap (B,3,h,w).
  torch::Tensor heatmap, indices, mask_2d, cls_ids;
  torch::Tensor size_2d, offset_2d, offset_3d, size_3d, depth, heading_bin, heading_res;
  torch::Tensor vis_depth;     // (B,K,7,7): the depth copied to every RoI sample
  int64_t NumObjects() const;  // slots with mask_2d set
};

TrainBatch Collate(const std::vector<TrainFrame>& frames);

struct TrainOutputs {
  DenseOutputs dense;
  bool has_rois = false;  // false when no slot of the batch has mask_2d set
  RoiOutputs rois;        // one RoI per masked slot, in (b, k) order
};

TrainOutputs ForwardTrain(MonoLssNetImpl& net, const TrainBatch& batch);

}  // namespace monolss::train
