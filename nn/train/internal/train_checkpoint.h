// Internal (torch): training checkpoints in the official format, {'epoch', 'model_state',
// 'optimizer_state'} with the optimizer's state_dict as torch.optim.Adam writes it (per-parameter
// step / exp_avg / exp_avg_sq, and the two parameter groups: biases without weight decay, then
// the rest), so PyTorch and the official code load them; plus a 'monolss' entry with what a
// resumed run needs to continue the same trajectory (HTL statistics, the position in the epoch,
// the generator state, the config).
#pragma once

#include <string>
#include <vector>

#include <torch/torch.h>

#include "monolss/nn/train/data/htl.h"
#include "monolss/nn/train/internal/monolss_net.h"

namespace monolss::train {

// The official build_optimizer: Adam, parameters named "*bias*" in group 0 without weight decay,
// the others in group 1.
std::unique_ptr<torch::optim::Adam> MakeOfficialAdam(MonoLssNetImpl& net, double lr, double weight_decay,
                                                     double eps = 1e-8);

struct TrainerState {
  int64_t epoch = 0;            // epochs completed
  int64_t batch_in_epoch = 0;   // batches of `epoch` already done (a checkpoint on interrupt)
  TermValues partial_sums{};    // their summed loss terms
  TermValues weights{1, 1, 1, 0, 0, 0, 0};  // the HTL weights of `epoch`
  TermValues last_epoch_loss{};  // the previous epoch's mean terms (HTL input)
  HierarchicalTaskLearning htl;
  torch::Tensor rng_state;      // LibTorch's default CPU generator
  std::string config_yaml;
};

void SaveTrainCheckpoint(const std::string& path, MonoLssNetImpl& net, torch::optim::Adam& optimizer,
                         const TrainerState& state);

// Loads model weights and, when given, the optimizer state and the trainer state (`state` must
// hold an HTL of the run's configuration). Official checkpoints (no 'monolss' entry) resume at
// their epoch with fresh HTL statistics. Throws Error naming the file.
void LoadTrainCheckpoint(const std::string& path, MonoLssNetImpl& net, torch::optim::Adam* optimizer,
                         TrainerState* state);

}  // namespace monolss::train
