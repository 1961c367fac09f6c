// Internal (torch): loading an official checkpoint's state_dict into a module by name.
#pragma once

#include <string>
#include <vector>

#include <torch/torch.h>

#include "nn/torch_file.h"

namespace monolss::nn {

// The model's state_dict in a torch.save file: {'model_state': ...} (official), {'state_dict':
// ...}, or a bare state_dict; a "module." prefix (DataParallel) is removed.
pickle::ValuePtr FindStateDict(const TorchFile& file, const std::string& source);

struct StateDictMismatch {
  std::vector<std::string> missing, unexpected, mis_shaped;
  bool Empty() const { return missing.empty() && unexpected.empty() && mis_shaped.empty(); }
  std::string Describe() const;
};

// Copies every tensor into the module's parameters and buffers. Strict: any missing,
// unexpected or mis-shaped tensor throws monolss::Error listing them all.
void LoadStateDict(torch::nn::Module& module, const TorchFile& file, const std::string& source);

// Writes {'epoch': epoch, 'model_state': OrderedDict} as the official save_checkpoint does (zip
// format; the state_dict in PyTorch's order, with _metadata: version 2 for BatchNorm, else 1),
// so that torch.load and the official code read it. Atomic.
void SaveCheckpoint(torch::nn::Module& module, int64_t epoch, const std::string& path);

}  // namespace monolss::nn
