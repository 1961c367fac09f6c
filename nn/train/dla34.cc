#include "monolss/nn/train/internal/dla34.h"

namespace monolss::train {
namespace {

namespace tnn = torch::nn;

tnn::Conv2d Conv(int in, int out, int kernel, int stride = 1, bool bias = false) {
  return tnn::Conv2d(
      tnn::Conv2dOptions(in, out, kernel).stride(stride).padding(kernel / 2).bias(bias));
}

tnn::Sequential ConvLevel(int in, int out, int stride) {
  return tnn::Sequential(Conv(in, out, 3, stride), tnn::BatchNorm2d(out),
                         tnn::ReLU(tnn::ReLUOptions(true)));
}

// Sequential(conv, BN[, ReLU]).
torch::Tensor RunConvBn(tnn::Sequential& seq, const torch::Tensor& x, bool relu) {
  torch::Tensor y = seq[1]->as<tnn::BatchNorm2d>()->forward(seq[0]->as<tnn::Conv2d>()->forward(x));
  return relu ? torch::relu_(y) : y;
}

}  // namespace

BasicBlockImpl::BasicBlockImpl(int in_channels, int out_channels, int stride) {
  conv1 = register_module("conv1", Conv(in_channels, out_channels, 3, stride));
  bn1 = register_module("bn1", tnn::BatchNorm2d(out_channels));
  conv2 = register_module("conv2", Conv(out_channels, out_channels, 3));
  bn2 = register_module("bn2", tnn::BatchNorm2d(out_channels));
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& residual) {
  torch::Tensor out = bn2(conv2(bn1(conv1(x)).relu_()));
  return torch::relu_(out.add_(residual.defined() ? residual : x));
}


RootImpl::RootImpl(int in_channels, int out_channels) {
  conv = register_module("conv", Conv(in_channels, out_channels, 1));
  bn = register_module("bn", tnn::BatchNorm2d(out_channels));
}

torch::Tensor RootImpl::forward(const std::vector<torch::Tensor>& inputs) {
  return bn(conv(torch::cat(inputs, 1))).relu_();
}


TreeImpl::TreeImpl(int levels, int in_channels, int out_channels, int stride, bool level_root,
                   int root_dim)
    : levels_(levels), stride_(stride), level_root_(level_root) {
  if (root_dim == 0) root_dim = 2 * out_channels;
  if (level_root) root_dim += in_channels;
  if (levels == 1) {
    block1_ = register_module("tree1", BasicBlock(in_channels, out_channels, stride));
    block2_ = register_module("tree2", BasicBlock(out_channels, out_channels, 1));
    root_ = register_module("root", Root(root_dim, out_channels));
  } else {
    tree1_ = register_module(
        "tree1", std::make_shared<TreeImpl>(levels - 1, in_channels, out_channels, stride, false));
    tree2_ = register_module(
        "tree2", std::make_shared<TreeImpl>(levels - 1, out_channels, out_channels, 1, false,
                                            root_dim + out_channels));
  }
  if (in_channels != out_channels) {
    project_ = register_module("project", tnn::Sequential(Conv(in_channels, out_channels, 1),
                                                          tnn::BatchNorm2d(out_channels)));
  }
}

torch::Tensor TreeImpl::forward(const torch::Tensor& x, const torch::Tensor& residual,
                                std::vector<torch::Tensor> children) {
  const torch::Tensor bottom = stride_ > 1 ? torch::max_pool2d(x, stride_, stride_) : x;
  if (level_root_) children.push_back(bottom);
  if (levels_ == 1) {
    // The residual of the first block is the projected input (the official code computes it
    // in every tree; a two-level tree's own projection is unused, as there).
    const torch::Tensor res = project_ ? RunConvBn(project_, bottom, false) : bottom;
    const torch::Tensor x1 = block1_(x, res);
    const torch::Tensor x2 = block2_(x1, torch::Tensor());
    std::vector<torch::Tensor> inputs = {x2, x1};
    inputs.insert(inputs.end(), children.begin(), children.end());
    return root_(inputs);
  }
  const torch::Tensor x1 = tree1_->forward(x);
  children.push_back(x1);
  return tree2_->forward(x1, torch::Tensor(), children);
}


Dla34Impl::Dla34Impl() {
  base_layer = register_module(
      "base_layer", tnn::Sequential(Conv(3, 16, 7), tnn::BatchNorm2d(16),
                                    tnn::ReLU(tnn::ReLUOptions(true))));
  level0 = register_module("level0", ConvLevel(16, 16, 1));
  level1 = register_module("level1", ConvLevel(16, 32, 2));
  level2 = register_module("level2", Tree(1, 32, 64, 2, false));
  level3 = register_module("level3", Tree(2, 64, 128, 2, true));
  level4 = register_module("level4", Tree(2, 128, 256, 2, true));
  level5 = register_module("level5", Tree(1, 256, 512, 2, true));
  fc = register_module("fc", Conv(512, 1000, 1, 1, true));
}

std::vector<torch::Tensor> Dla34Impl::forward(const torch::Tensor& image) {
  std::vector<torch::Tensor> levels;
  torch::Tensor x = RunConvBn(base_layer, image, true);
  levels.push_back(x = RunConvBn(level0, x, true));
  levels.push_back(x = RunConvBn(level1, x, true));
  levels.push_back(x = level2(x));
  levels.push_back(x = level3(x));
  levels.push_back(x = level4(x));
  levels.push_back(level5(x));
  return levels;
}


}  // namespace monolss::train
