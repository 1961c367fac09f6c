#include "monolss/nn/train/internal/monolss_net.h"

namespace monolss::train {
namespace {

namespace tnn = torch::nn;

tnn::Conv2d Conv(int in, int out, int kernel) {
  return tnn::Conv2d(tnn::Conv2dOptions(in, out, kernel).padding(kernel / 2).bias(true));
}

// 3x3 conv 64->256, ReLU, 1x1 conv 256->C: keys .0 and .2.
tnn::Sequential DenseHead(int out) {
  return tnn::Sequential(Conv(64, 256, 3), tnn::ReLU(tnn::ReLUOptions(true)), Conv(256, out, 1));
}

// 3x3 conv 69->256, BN, ReLU, global average pool, 1x1 conv 256->C: keys .0, .1, .4.
tnn::Sequential PooledHead(int out) {
  return tnn::Sequential(Conv(69, 256, 3), tnn::BatchNorm2d(256), tnn::ReLU(tnn::ReLUOptions(true)),
                         tnn::AdaptiveAvgPool2d(tnn::AdaptiveAvgPool2dOptions(1)),
                         Conv(256, out, 1));
}

// 3x3 conv 69->256, LeakyReLU(0.01), 1x1 conv 256->1: a 7x7 map per RoI; keys .0 and .2.
tnn::Sequential MapHead() {
  return tnn::Sequential(Conv(69, 256, 3), tnn::LeakyReLU(tnn::LeakyReLUOptions().negative_slope(0.01)),
                         Conv(256, 1, 1));
}

}  // namespace

MonoLssNetImpl::MonoLssNetImpl() {
  backbone = register_module("backbone", Dla34());
  feat_up = register_module("feat_up", DlaUp());
  heatmap = register_module("heatmap", DenseHead(3));
  offset_2d = register_module("offset_2d", DenseHead(2));
  size_2d = register_module("size_2d", DenseHead(2));
  offset_3d = register_module("offset_3d", PooledHead(2));
  size_3d = register_module("size_3d", PooledHead(3));
  heading = register_module("heading", PooledHead(24));
  // Registration order = the official one, so that saved state_dicts list keys in its order.
  vis_depth = register_module("vis_depth", MapHead());
  att_depth = register_module("att_depth", MapHead());
  vis_depth_uncer = register_module("vis_depth_uncer", MapHead());
  att_depth_uncer = register_module("att_depth_uncer", MapHead());
  attention = register_module("attention", MapHead());
  // Class mean sizes [h, w, l] (Pedestrian, Car, Cyclist); the official forward never reads them.
  mean_size = register_parameter(
      "mean_size",
      torch::tensor({1.76255119, 0.66068622, 0.84422524, 1.52563191462, 1.62856739989,
                     3.88311640418, 1.73698127, 0.59706367, 1.76282397},
                    torch::kFloat32)
          .view({3, 3}),
      /*requires_grad=*/false);
}

DenseOutputs MonoLssNetImpl::ForwardDense(const torch::Tensor& input) {
  const std::vector<torch::Tensor> levels = backbone(input);
  DenseOutputs out;
  out.backbone_level5 = levels[5];
  out.feature = feat_up(std::vector<torch::Tensor>(levels.begin() + 2, levels.end()));
  out.heatmap_logits = heatmap->forward(out.feature);
  out.offset_2d = offset_2d->forward(out.feature);
  out.size_2d = size_2d->forward(out.feature);
  return out;
}

RoiHeadOutputs MonoLssNetImpl::ForwardRoiHeads(const torch::Tensor& roi) {
  RoiHeadOutputs out;
  out.offset_3d = offset_3d->forward(roi).flatten(1);
  out.size_3d = size_3d->forward(roi).flatten(1);
  out.heading = heading->forward(roi).flatten(1);
  out.vis_depth_raw = vis_depth->forward(roi);
  out.vis_depth_uncer = vis_depth_uncer->forward(roi);
  out.attention = attention->forward(roi);
  return out;
}

}  // namespace monolss::train
