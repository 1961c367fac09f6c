// Internal (torch): the MonoLSS network with the official module names: backbone (DLA-34),
// feat_up (DLAUp), the 2D heads heatmap/offset_2d/size_2d, and the 3D heads on the 69x7x7 RoI
// tensor: offset_3d, size_3d, heading (pooled) and vis_depth, vis_depth_uncer, attention (per
// sample). att_depth and att_depth_uncer exist in official checkpoints and load, but are not run.
#pragma once

#include <torch/torch.h>

#include "monolss/nn/train/internal/dla34.h"
#include "monolss/nn/train/internal/dla_up.h"

namespace monolss::train {

struct DenseOutputs {
  torch::Tensor backbone_level5;  // 512 @ 1/32
  torch::Tensor feature;          // 64 @ 1/4 (96x320 for a 384x1280 input)
  torch::Tensor heatmap_logits;   // 3 classes: Pedestrian, Car, Cyclist
  torch::Tensor offset_2d, size_2d;
};

struct RoiHeadOutputs {
  torch::Tensor offset_3d, size_3d, heading;                // (N,2) (N,3) (N,24)
  torch::Tensor vis_depth_raw, vis_depth_uncer, attention;  // (N,1,7,7) each
};

class MonoLssNetImpl : public torch::nn::Module {
 public:
  MonoLssNetImpl();
  DenseOutputs ForwardDense(const torch::Tensor& input);
  RoiHeadOutputs ForwardRoiHeads(const torch::Tensor& roi_feature);

 private:
  Dla34 backbone{nullptr};
  DlaUp feat_up{nullptr};
  torch::nn::Sequential heatmap{nullptr}, offset_2d{nullptr}, size_2d{nullptr};
  torch::nn::Sequential offset_3d{nullptr}, size_3d{nullptr}, heading{nullptr};
  torch::nn::Sequential vis_depth{nullptr}, vis_depth_uncer{nullptr}, attention{nullptr};
  torch::nn::Sequential att_depth{nullptr}, att_depth_uncer{nullptr};
  torch::Tensor mean_size;
};
TORCH_MODULE(MonoLssNet);

}  // namespace monolss::train
