// Every hyper-parameter of `monolss train`, with the official recipe (lib/kitti.yaml and the
// official helpers) as defaults. Read from a YAML file laid out like the official kitti.yaml
// (sections dataset, model, optimizer, lr_scheduler, trainer, tester, plus lss and htl), and
// overridable key by key ("optimizer.lr=0.0005"). Torch-free.
#pragma once

#include <string>
#include <vector>

#include "monolss/nn/train/data/augment.h"
#include "monolss/nn/train/data/lr_schedule.h"

namespace monolss::train {

struct TrainConfig {
  // dataset
  int batch_size = 16;
  int num_workers = 2;  // frames loaded in parallel, one batch ahead
  bool class_merging = false;
  double random_flip = 0.5, random_crop = 0.5, scale = 0.4, shift = 0.1;
  double mixup = 0.5;  // MixUp3D probability
  std::string flip_camera = "exact";  // or "official" (see nn/train/data/augment.h)
  double mixup_beta_alpha = 0;        // > 0: MixUp3D weight from Beta(a, a) instead of 0.5
  // model
  int input_width = 1280, input_height = 384;
  // optimizer (Adam; no weight decay on biases)
  double weight_decay = 1e-5;
  double adam_eps = 1e-8;
  // lr_scheduler (lr is optimizer.lr)
  LrSchedule lr;
  // trainer
  int max_epoch = 600;
  int eval_start = 10, eval_frequency = 10, save_frequency = 10, disp_frequency = 50;
  int accumulate = 1;   // batches per optimizer step
  int seed = 444;
  int threads = 0;      // LibTorch intra-op threads; 0: one per core
  bool e0_pass = true;  // the official no-grad pass over the train set before epoch 0
  bool freeze_bn = false;  // BatchNorm from its running statistics (not the official recipe)
  // lss
  bool lss = true;
  int lss_start_epoch = -1;  // -1: the paper's 0.3 x max_epoch; the official code uses 100
  std::string lss_variant = "official";  // or "paper"
  double lss_ratio_threshold = 1000, lss_tau = 1;
  // htl
  bool htl = true;
  int htl_stat_epochs = 5, htl_total_epochs = 140;
  // tester
  double threshold = 0.2;
  std::vector<std::string> eval_classes = {"Car"};

  AugmentOptions Augmentation() const;
  int LssStartEpoch() const;
  std::string Validate() const;  // empty when valid
  std::string ToYaml() const;
};

// Loads a config file (missing keys keep their defaults; unknown keys are errors naming the file
// and key).
TrainConfig LoadTrainConfig(const std::string& path);
TrainConfig ParseTrainConfig(const std::string& yaml_text, const std::string& source);
// Applies "section.key=value" to the config; throws Error naming the override.
void ApplyOverride(const std::string& assignment, TrainConfig* config);

}  // namespace monolss::train
