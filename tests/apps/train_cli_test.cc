// `monolss train` end to end: errors for bad configs, --print-config, --dump-batch, and
// data-parallel training: two ranks on 127.0.0.1 (Gloo) end with the parameters of one process
// with the same global batch.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "monolss/core/split.h"
#include "monolss/nn/torchio/torch_file.h"
#include "tests/apps/cli_support.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;
using testing::RunMonolss;
using testing::RunResult;

std::string Kitti() { return testing::SharedDir() + "/kitti"; }

TEST(TrainCli, BadConfigsAndArgumentsAreClearErrors) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  const std::string config = dir.Write("bad.yaml", "trainer:\n  max_epochs: 3\n");
  RunResult r = RunMonolss("train --kitti-root " + Kitti() + " --train-split train --out " + dir.path() +
                           "/out --config " + config);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bad.yaml: unknown setting 'trainer.max_epochs'"), std::string::npos) << r.output;
  r = RunMonolss("train --kitti-root " + Kitti() + " --train-split no_such_split --out " + dir.path() + "/out");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no_such_split"), std::string::npos) << r.output;
  r = RunMonolss("train --print-config --set optimizer.lr=banana");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("optimizer.lr"), std::string::npos) << r.output;
  r = RunMonolss("train --print-config --set lss.start_epoch=50 --epochs 150");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("max_epoch: 150"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("start_epoch: 50"), std::string::npos) << r.output;
}

TEST(TrainCli, DumpBatchDrawsTheAugmentedFrames) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  const std::string split = dir.Write("split.txt", "000000\n000003\n");
  const RunResult r = RunMonolss("train --kitti-root " + Kitti() + " --train-split " + split + " --batch-size 2 --dump-batch " +
                                 dir.path() + "/dump --set dataset.random_flip=1 --set dataset.mixup=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(dir.path() + "/dump")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 2);
}

// MixUp3D on a synthetic root whose val frames are deleted: a training run reads no val frame.
TEST(TrainCli, MixupTrainingNeverReadsAValFrame) {
  testing::ScratchDir dir;
  ASSERT_EQ(RunMonolss("synth scenes --out " + dir.path() + "/root --frames 16 --seed 4").exit_code, 0);
  for (const std::string& id : ReadSplitFile(dir.path() + "/root/ImageSets/val.txt")) {
    for (const char* part : {"image_2/", "label_2/", "calib/"}) {
      const std::string ext = std::string(part) == "image_2/" ? ".png" : ".txt";
      ASSERT_TRUE(fs::remove(dir.path() + "/root/training/" + part + id + ext)) << id;
    }
  }
  const RunResult r = RunMonolss("train --kitti-root " + dir.path() + "/root --train-split train --out " + dir.path() +
                                 "/out --epochs 1 --batch-size 4 --threads 2 --quiet --set model.input_width=256 "
                                 "--set model.input_height=96 --set dataset.mixup=1 --set dataset.random_flip=0.5");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.path() + "/out/checkpoints/checkpoint_epoch_1.pth"));
}

double MaxDifference(const std::string& a_path, const std::string& b_path, double* max_value) {
  const torchio::TorchFile a = torchio::ReadTorchFile(a_path), b = torchio::ReadTorchFile(b_path);
  const torchio::pickle::ValuePtr sa = a.root->Get("model_state"), sb = b.root->Get("model_state");
  double worst = 0;
  *max_value = 0;
  for (const auto& [key, value] : sa->dict) {
    const torchio::pickle::ValuePtr other = sb->Get(key->s);
    EXPECT_TRUE(other) << key->s;
    if (!other) continue;
    for (int64_t i = 0; i < value->tensor.NumElements(); ++i) {
      const double x = torchio::TensorElement(a, value->tensor, i), y = torchio::TensorElement(b, other->tensor, i);
      worst = std::max(worst, std::fabs(x - y));
      *max_value = std::max(*max_value, std::fabs(x));
    }
  }
  return worst;
}

TEST(TrainCli, TwoRanksEqualOneProcessWithTheSameGlobalBatch) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  const std::string split = dir.Write("split.txt", "000000\n000003\n");
  // LSS off (its Gumbel draws are per rank) and BatchNorm frozen (per-rank batch statistics
  // differ by design); 000000 and 000003 hold one object each, so the mean of the per-rank losses
  // is the loss of the whole batch. Adam with eps 1e4 steps by about lr / eps x gradient: with the default
  // eps it turns noise-level gradients into lr-sized steps (a single process on 1 and on 2
  // threads then differs by 5e-4), which would hide a wrong all-reduce.
  const std::string config = dir.Write("ddp.yaml",
      "dataset:\n  random_flip: 0.5\n  random_crop: 0.5\n  mixup: 0\nmodel:\n  input_width: 256\n  input_height: 96\n"
      "optimizer:\n  lr: 0.01\n  eps: 10000\nlr_scheduler:\n  warmup: false\n"
      "trainer:\n  max_epoch: 3\n  save_frequency: 3\n  threads: 1\n  freeze_bn: true\nlss:\n  enabled: false\n");
  const std::string common = "train --kitti-root " + Kitti() + " --train-split " + split + " --config " + config + " --quiet";
  const RunResult single = RunMonolss(common + " --batch-size 2 --out " + dir.path() + "/single");
  ASSERT_EQ(single.exit_code, 0) << single.output;

  const int port = 20000 + static_cast<int>(::getpid() % 20000);
  std::string script = "set -u\n";
  for (int rank = 0; rank < 2; ++rank) {
    script += "RANK=" + std::to_string(rank) + " WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(port) +
              " " + MONOLSS_BINARY + " " + common + " --batch-size 1 --out " + dir.path() + "/ddp > " + dir.path() +
              "/rank" + std::to_string(rank) + ".log 2>&1 &\npid" + std::to_string(rank) + "=$!\n";
  }
  script += "wait $pid0 && wait $pid1\n";
  ASSERT_EQ(std::system(("bash " + dir.Write("ranks.sh", script)).c_str()), 0)
      << testing::ReadFile(dir.path() + "/rank0.log") << testing::ReadFile(dir.path() + "/rank1.log");
  double max_value = 0;
  const double diff = MaxDifference(dir.path() + "/single/checkpoints/checkpoint_epoch_3.pth",
                                    dir.path() + "/ddp/checkpoints/checkpoint_epoch_3.pth", &max_value);
  // The parameters moved much more than they differ: the comparison is not between two copies of
  // the initialisation.
  double unused = 0;
  ASSERT_EQ(RunMonolss(common + " --batch-size 2 --epochs 1 --set trainer.save_frequency=1 --out " + dir.path() +
                       "/one_epoch").exit_code, 0);
  const double moved = MaxDifference(dir.path() + "/single/checkpoints/checkpoint_epoch_3.pth",
                                     dir.path() + "/one_epoch/checkpoints/checkpoint_epoch_1.pth", &unused);
  EXPECT_GT(moved, 1e-5);
  EXPECT_LT(diff, 1e-3 * moved) << "largest parameter " << max_value << ", moved by up to " << moved;
  // Gradient accumulation: two batches of one frame per step are one batch of two.
  ASSERT_EQ(RunMonolss(common + " --batch-size 1 --set trainer.accumulate=2 --out " + dir.path() + "/accumulated").exit_code, 0);
  EXPECT_LT(MaxDifference(dir.path() + "/single/checkpoints/checkpoint_epoch_3.pth",
                          dir.path() + "/accumulated/checkpoints/checkpoint_epoch_3.pth", &unused),
            1e-3 * moved);
  // Rank 0 alone writes the logs.
  EXPECT_TRUE(fs::exists(dir.path() + "/ddp/train_log.csv"));
  const std::string log = testing::ReadFile(dir.path() + "/ddp/train_log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 4) << log;
}

}  // namespace
}  // namespace monolss
