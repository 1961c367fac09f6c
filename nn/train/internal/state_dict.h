// Internal (torch): loading an official checkpoint's state_dict into a module by name.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "monolss/nn/torchio/state_dict.h"

namespace monolss::train {

// Copies every tensor into the module's parameters and buffers. Strict: any missing,
// unexpected or mis-shaped tensor throws monolss::Error listing them all.
void LoadStateDict(torch::nn::Module& module, const torchio::TorchFile& file, const std::string& source);

// Writes {'epoch': epoch, 'model_state': OrderedDict} as the official save_checkpoint does (zip
// format; the state_dict in PyTorch's order, with _metadata: version 2 for BatchNorm, else 1),
// so that torch.load and the official code read it. Atomic.
void SaveCheckpoint(torch::nn::Module& module, int64_t epoch, const std::string& path);

// Builders of the pickle tree that checkpoints are written from.
torchio::pickle::ValuePtr NewValue(torchio::pickle::Value::Kind kind);
torchio::pickle::ValuePtr Str(const std::string& s);
torchio::pickle::ValuePtr IntValue(int64_t i);
// A tensor, its bytes added to `storages` under the next free key.
torchio::pickle::ValuePtr TensorValue(const torch::Tensor& tensor, std::map<std::string, torchio::TorchStorage>* storages);
// The module's state_dict as an OrderedDict with _metadata.
torchio::pickle::ValuePtr ModelStateValue(torch::nn::Module& module, std::map<std::string, torchio::TorchStorage>* storages);

}  // namespace monolss::train
