// A model's state_dict inside a torch.save file, read by name without LibTorch: where it sits in
// the file, its tensors as float arrays, and the report of names that do not fit a network.
#pragma once

#include <string>
#include <vector>

#include "monolss/nn/torchio/torch_file.h"

namespace monolss::torchio {

// The model's state_dict in a torch.save file: {'model_state': ...} (official), {'state_dict':
// ...}, {'model': ...}, or a bare state_dict. Throws monolss::Error naming `source` otherwise.
pickle::ValuePtr FindStateDict(const TorchFile& file, const std::string& source);

// The state_dict's tensor entries by name, a DataParallel "module." prefix removed, in file order.
std::vector<std::pair<std::string, pickle::TensorRef>> StateDictTensors(const TorchFile& file,
                                                                        const std::string& source);

// A tensor's elements in row-major order of its sizes, converted to float (views and strides
// followed; a contiguous float32 tensor is one copy).
std::vector<float> TensorAsFloats(const TorchFile& file, const pickle::TensorRef& tensor);

// The names of a checkpoint that do not fit a network, for one error message listing them all.
struct StateDictMismatch {
  std::vector<std::string> missing, unexpected, mis_shaped;
  bool Empty() const { return missing.empty() && unexpected.empty() && mis_shaped.empty(); }
  std::string Describe() const;
};

// "name 2d [3,4,]": a mis-shaped tensor as StateDictMismatch lists it.
std::string DescribeShape(const std::string& name, const std::vector<int64_t>& sizes);

}  // namespace monolss::torchio
