// Training MonoLSS (the official trainer, lib/helpers/trainer_helper.py, in C++): Adam with the
// official groups, cosine warm-up and step decays, HTL loss weights, LSS after its warm-up,
// train-mode BatchNorm, gradient accumulation, evaluation on a validation split with the
// project's evaluator, checkpoints in the official format, exact resume, CSV / JSON-lines logs
// and PNG curves. No torch types here.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "monolss/nn/train/data/train_config.h"

namespace monolss::train {

struct TrainRun {
  std::string kitti_root, train_split, val_split;  // val_split may be empty: no evaluation
  std::string out_dir;
  std::string resume;        // a checkpoint to continue from (ours or the official code's)
  std::string init_weights;  // start from these weights (a state_dict) instead of the official init
  const std::atomic<bool>* stop = nullptr;  // set (e.g. on SIGINT): checkpoint and return
  bool quiet = false;        // no progress bars
  // When set: write the first batch of epoch 1 as augmented, with its targets drawn, as
  // DIR/<position>_<id>.png, and return without training.
  std::string dump_batch_dir;
};

struct TrainSummary {
  int epochs_done = 0;
  bool interrupted = false;
  std::vector<std::vector<double>> epoch_losses;  // per epoch run now: the 7 mean terms
  std::string last_checkpoint;
  double images_per_second = 0;  // over the training steps of this run
};

// Writes OUT/config.yaml, OUT/train_log.csv and .jsonl, OUT/eval_log.csv and .jsonl,
// OUT/checkpoints/checkpoint_epoch_N.pth, OUT/loss_curves.png and OUT/ap_curves.png.
// Throws monolss::Error for an invalid config or unreadable data, naming the file.
TrainSummary Train(const train::TrainConfig& config, const TrainRun& run);

}  // namespace monolss::train
