// Internal (torch): turning the TensorRefs of a TorchFile into torch::Tensors. Views keep their
// storage offset and strides, and tensors that share a storage in the file share one here.
#pragma once

#include <map>
#include <string>

#include <torch/torch.h>

#include "monolss/nn/torchio/torch_file.h"

namespace monolss::train {

class TorchTensors {
 public:
  explicit TorchTensors(const torchio::TorchFile& file) : file_(file) {}
  torch::Tensor Get(const torchio::pickle::TensorRef& ref);

 private:
  const torchio::TorchFile& file_;
  std::map<std::string, torch::Tensor> storages_;  // 1-D tensor over each storage
};

}  // namespace monolss::train
