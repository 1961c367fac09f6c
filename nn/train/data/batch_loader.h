// The frames of one epoch for training: a seeded order over the split, each frame augmented
// with draws seeded by (epoch seed, position), so values do not depend on the loading threads
// and a resumed epoch sees the same frames; loaded in parallel one batch ahead. With several
// ranks, each takes its share of every global batch (a distributed sampler). Torch-free.
#pragma once

#include <future>
#include <memory>
#include <string>
#include <vector>

#include "monolss/core/kitti_root.h"
#include "monolss/nn/train/data/train_config.h"
#include "monolss/nn/train/data/train_frame.h"

namespace monolss::train {

class BatchLoader {
 public:
  BatchLoader(const KittiRoot& root, std::vector<std::string> ids, const FrameGeometry& geometry,
              const TrainConfig& config, int rank = 0, int world = 1);

  // Global batches (batch_size frames per rank); the last may be short, or empty on a rank.
  int NumBatches() const;
  // Shuffles (and augments) with `seed`; the next batch is `first_batch`.
  void StartEpoch(uint64_t seed, bool shuffle_and_augment, int first_batch);
  // This rank's frames of the next batch.
  std::vector<TrainFrame> Next();

 private:
  TrainFrame Load(size_t position) const;
  void Prefetch();

  const KittiRoot& root_;
  std::vector<std::string> ids_;
  FrameGeometry geometry_;
  AugmentOptions augment_;
  int batch_size_, workers_, rank_, world_;
  std::unique_ptr<SplitFrames> partners_;
  std::vector<int> order_;
  uint64_t seed_ = 0;
  bool augmenting_ = false;
  int next_ = 0;
  std::future<std::vector<TrainFrame>> pending_;
};

}  // namespace monolss::train
