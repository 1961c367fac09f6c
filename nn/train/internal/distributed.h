// Internal (torch): data-parallel training over torch.distributed's c10d with the Gloo backend
// on CPU (a CUDA build of LibTorch would use NCCL the same way). One process per rank, started
// by environment as torchrun sets it: RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT (rank 0 serves
// the TCP store). Gradients are summed over ranks and divided by the world size.
#pragma once

#include <memory>
#include <vector>

#include <torch/torch.h>

namespace monolss::train {

class Distributed {
 public:
  // A single process (rank 0 of 1) unless WORLD_SIZE > 1 is set; throws Error for an invalid
  // environment (naming the variable) or when the group cannot be formed.
  static std::unique_ptr<Distributed> FromEnvironment();
  ~Distributed();

  int rank() const { return rank_; }
  int world() const { return world_; }
  bool is_main() const { return rank_ == 0; }

  // In place: every tensor becomes the mean over ranks (one coalesced all-reduce).
  void AverageInPlace(const std::vector<torch::Tensor>& tensors);
  void AverageGradients(torch::nn::Module& module);
  // Parameters and buffers of rank 0 to every rank.
  void BroadcastFromMain(torch::nn::Module& module);
  // True on every rank when any rank passes true.
  bool Any(bool flag);

 private:
  Distributed() = default;
  struct Group;
  int rank_ = 0, world_ = 1;
  std::unique_ptr<Group> group_;
};

}  // namespace monolss::train
