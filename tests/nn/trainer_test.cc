// Training checkpoints (official format with optimizer state, read back by us and by PyTorch)
// and the trainer end to end on the real frames 000000 and 000003 at a small input size:
// losses fall, logs and curves are written, and an interrupted or resumed run ends with exactly
// the parameters of an uninterrupted one.
#include <atomic>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "monolss/nn/train/internal/official_init.h"
#include "monolss/nn/train/internal/state_dict.h"
#include "monolss/nn/train/internal/torch_tensors.h"
#include "monolss/nn/train/internal/train_checkpoint.h"
#include "monolss/nn/train/trainer.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;

// One Adam step on made-up gradients, so that every parameter has optimizer state.
void FakeStep(train::MonoLssNetImpl& net, torch::optim::Adam& opt, double value) {
  for (auto& p : net.parameters()) {
    if (p.requires_grad()) p.mutable_grad() = torch::full_like(p, value);
  }
  opt.step();
}

TEST(TrainCheckpoint, RoundTripsModelOptimizerAndTrainerState) {
  torch::manual_seed(3);
  train::MonoLssNet net;
  train::InitializeLikeOfficial(*net);
  auto opt = train::MakeOfficialAdam(*net, 1e-3, 1e-5);
  FakeStep(*net, *opt, 0.5);
  FakeStep(*net, *opt, -0.25);
  train::TrainerState state;
  state.epoch = 7;
  state.batch_in_epoch = 3;
  state.partial_sums = {1, 2, 3, 4, 5, 6, 7};
  state.weights = {1, 1, 1, 0.5, 0.5, 0.5, 0.25};
  state.htl.ComputeWeights({9, 9, 9, 9, 9, 9, 9}, 0);
  state.rng_state = torch::globalContext().defaultGenerator(torch::kCPU).get_state();
  state.config_yaml = "trainer:\n  max_epoch: 9\n";
  testing::ScratchDir dir;
  const std::string path = dir.path() + "/ckpt.pth";
  train::SaveTrainCheckpoint(path, *net, *opt, state);

  train::MonoLssNet other;
  auto other_opt = train::MakeOfficialAdam(*other, 1e-3, 1e-5);
  train::TrainerState loaded;
  train::LoadTrainCheckpoint(path, *other, other_opt.get(), &loaded);
  EXPECT_EQ(loaded.epoch, 7);
  EXPECT_EQ(loaded.batch_in_epoch, 3);
  EXPECT_EQ(loaded.partial_sums, state.partial_sums);
  EXPECT_EQ(loaded.weights, state.weights);
  EXPECT_EQ(loaded.htl.past.size(), 1u);
  EXPECT_TRUE(torch::equal(loaded.rng_state, state.rng_state));
  EXPECT_EQ(loaded.config_yaml, state.config_yaml);
  // The same next step from both: identical parameters.
  FakeStep(*net, *opt, 0.125);
  FakeStep(*other, *other_opt, 0.125);
  const auto a = net->named_parameters(), b = other->named_parameters();
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), b[p.key()])) << p.key();

  // The file is the official layout: two groups, biases first without weight decay.
  const torchio::TorchFile file = torchio::ReadTorchFile(path);
  const torchio::pickle::ValuePtr groups = file.root->Get("optimizer_state")->Get("param_groups");
  ASSERT_EQ(groups->items.size(), 2u);
  EXPECT_EQ(groups->items[0]->Get("params")->items.size(), 77u);
  EXPECT_EQ(groups->items[1]->Get("params")->items.size(), 135u);
  EXPECT_EQ(groups->items[0]->Get("weight_decay")->f, 0.0);
  EXPECT_EQ(groups->items[1]->Get("weight_decay")->f, 1e-5);

  // PyTorch reads it (Debian's python3-torch, a test-time tool) when it is installed.
  if (std::system("/usr/bin/python3 -c 'import torch' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "SKIPPED the torch.load check: python3-torch is not installed";
  }
  const std::string script = dir.Write("check.py",
      "import sys, torch\n"
      "c = torch.load(sys.argv[1])\n"
      "o = c['optimizer_state']\n"
      "assert c['epoch'] == 7 and len(c['model_state']) == 374\n"
      "assert len(o['state']) == 211, len(o['state'])\n"
      "assert 77 not in o['state']  # mean_size: no gradient, no state\n"
      "s = o['state'][78]\n"
      "assert float(s['step']) == 2 and s['exp_avg'].shape == c['model_state']['backbone.base_layer.0.weight'].shape\n"
      "buffers = ('running_mean', 'running_var', 'num_batches_tracked')\n"
      "params = [(k, torch.nn.Parameter(v.clone())) for k, v in c['model_state'].items() if not k.endswith(buffers)]\n"
      "biases = [p for k, p in params if 'bias' in k]\n"
      "weights = [p for k, p in params if 'bias' not in k]\n"
      "opt = torch.optim.Adam([{'params': biases, 'weight_decay': 0}, {'params': weights, 'weight_decay': 1e-5}])\n"
      "opt.load_state_dict(o)\n"
      "for _, p in params[1:]: p.grad = torch.ones_like(p)\n"
      "opt.step()\n"
      "print('ok')\n");
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " " + path + " > /dev/null").c_str()), 0);
}

TEST(TrainCheckpoint, ResumesFromTheOfficialFixtureCheckpoint) {
  MONOLSS_REQUIRE_SHARED();
  train::MonoLssNet net;
  auto opt = train::MakeOfficialAdam(*net, 1e-3, 1e-5);
  train::TrainerState state;
  train::LoadTrainCheckpoint(testing::SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth", *net,
                          opt.get(), &state);
  EXPECT_EQ(state.epoch, 2);
  EXPECT_TRUE(opt->state().empty());  // the fixture's optimizer state is fresh
}

class TrainerRun : public ::testing::Test {
 protected:
  void SetUp() override {
    if (testing::SharedDir().empty()) GTEST_SKIP() << "SKIPPED: the shared data directory (../shared) is absent";
    split_ = dir_.Write("split.txt", "000000\n000003\n");
    config_.random_flip = config_.random_crop = config_.mixup = 0;
    config_.input_width = 256;
    config_.input_height = 96;
    config_.batch_size = 1;
    config_.max_epoch = 4;
    config_.eval_start = 4;
    config_.eval_frequency = 4;
    config_.save_frequency = 2;
    config_.lss_start_epoch = 2;
    config_.threads = 2;
    config_.eval_classes = {"Car", "Pedestrian"};
  }
  train::TrainRun Run(const std::string& name) const {
    train::TrainRun r;
    r.kitti_root = testing::SharedDir() + "/kitti";
    r.train_split = split_;
    r.val_split = split_;
    r.out_dir = dir_.path() + "/" + name;
    r.quiet = true;
    return r;
  }
  static torch::Tensor Param(const std::string& checkpoint, const std::string& key) {
    const torchio::TorchFile f = torchio::ReadTorchFile(checkpoint);
    train::TorchTensors t(f);
    return t.Get(f.root->Get("model_state")->Get(key)->tensor).clone();
  }
  testing::ScratchDir dir_;
  std::string split_;
  train::TrainConfig config_;
};

TEST_F(TrainerRun, TrainsWritesLogsAndResumesOnTheSameTrajectory) {
  const train::TrainSummary full = train::Train(config_, Run("full"));
  ASSERT_EQ(full.epochs_done, 4);
  EXPECT_LT(full.epoch_losses.back()[0], full.epoch_losses.front()[0]);  // the heatmap loss falls
  for (const char* f : {"config.yaml", "train_log.csv", "train_log.jsonl", "eval_log.csv", "eval_log.jsonl",
                        "loss_curves.png", "ap_curves.png", "checkpoints/checkpoint_epoch_2.pth",
                        "checkpoints/checkpoint_epoch_4.pth"}) {
    EXPECT_TRUE(fs::exists(dir_.path() + "/full/" + f)) << f;
  }
  const std::string eval_log = testing::ReadFile(dir_.path() + "/full/eval_log.csv");
  EXPECT_NE(eval_log.find("\n4,Car,"), std::string::npos) << eval_log;
  EXPECT_NE(eval_log.find("\n4,Pedestrian,"), std::string::npos) << eval_log;

  // Resumed from the epoch-2 checkpoint: the same parameters at the end.
  train::TrainRun resumed = Run("resumed");
  resumed.resume = dir_.path() + "/full/checkpoints/checkpoint_epoch_2.pth";
  const train::TrainSummary second = train::Train(config_, resumed);
  EXPECT_EQ(second.epochs_done, 2);
  // Interrupted after its first batch, then resumed from the interrupt checkpoint.
  std::atomic<bool> stop{true};
  train::TrainRun interrupted = Run("interrupted");
  interrupted.stop = &stop;
  const train::TrainSummary cut = train::Train(config_, interrupted);
  EXPECT_TRUE(cut.interrupted);
  train::TrainRun continued = Run("interrupted");
  continued.resume = cut.last_checkpoint;
  train::Train(config_, continued);

  for (const char* key : {"backbone.base_layer.0.weight", "heatmap.2.bias", "vis_depth.2.weight", "attention.2.bias",
                          "backbone.base_layer.1.running_mean"}) {
    const torch::Tensor want = Param(dir_.path() + "/full/checkpoints/checkpoint_epoch_4.pth", key);
    EXPECT_TRUE(torch::equal(Param(dir_.path() + "/resumed/checkpoints/checkpoint_epoch_4.pth", key), want)) << key;
    EXPECT_TRUE(torch::equal(Param(dir_.path() + "/interrupted/checkpoints/checkpoint_epoch_4.pth", key), want)) << key;
  }
}

TEST_F(TrainerRun, RejectsInvalidConfigAndMissingSplit) {
  train::TrainConfig bad = config_;
  bad.random_flip = 1.5;  // not a probability
  EXPECT_THROW(train::Train(bad, Run("bad")), Error);
  train::TrainRun missing = Run("missing");
  missing.train_split = dir_.path() + "/no_such_split.txt";
  EXPECT_THROW(train::Train(config_, missing), Error);
}

}  // namespace
}  // namespace monolss
