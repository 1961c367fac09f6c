// Internal (torch): the DLA-34 backbone of the official MonoLSS code (ucbdrive's DLA: levels
// [1,1,1,2,2,1], channels [16,32,64,128,256,512], BasicBlocks, no deformable convolutions).
// Module names equal the official state_dict keys under "backbone.".
#pragma once

#include <vector>

#include <torch/torch.h>

namespace monolss::train {

class BasicBlockImpl : public torch::nn::Module {
 public:
  BasicBlockImpl(int in_channels, int out_channels, int stride);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& residual);

 private:
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
};
TORCH_MODULE(BasicBlock);

class RootImpl : public torch::nn::Module {
 public:
  RootImpl(int in_channels, int out_channels);
  torch::Tensor forward(const std::vector<torch::Tensor>& inputs);

 private:
  torch::nn::Conv2d conv{nullptr};
  torch::nn::BatchNorm2d bn{nullptr};
};
TORCH_MODULE(Root);

// A DLA tree of 1 or 2 levels (two levels are a tree of trees).
class TreeImpl : public torch::nn::Module {
 public:
  TreeImpl(int levels, int in_channels, int out_channels, int stride, bool level_root,
           int root_dim = 0);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& residual = {},
                        std::vector<torch::Tensor> children = {});

 private:
  int levels_, stride_;
  bool level_root_;
  BasicBlock block1_{nullptr}, block2_{nullptr};
  std::shared_ptr<TreeImpl> tree1_, tree2_;
  Root root_{nullptr};
  torch::nn::Sequential project_{nullptr};
};
TORCH_MODULE(Tree);

class Dla34Impl : public torch::nn::Module {
 public:
  Dla34Impl();
  // The outputs of levels 0..5 (16@1, 32@1/2, 64@1/4, 128@1/8, 256@1/16, 512@1/32).
  std::vector<torch::Tensor> forward(const torch::Tensor& image);

 private:
  torch::nn::Sequential base_layer{nullptr}, level0{nullptr}, level1{nullptr};
  Tree level2{nullptr}, level3{nullptr}, level4{nullptr}, level5{nullptr};
  torch::nn::Conv2d fc{nullptr};  // ImageNet classifier: loaded with the weights, never run
};
TORCH_MODULE(Dla34);

}  // namespace monolss::train
