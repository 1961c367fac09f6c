// monolss-train: trains MonoLSS on a KITTI root (nn/train/trainer.h, docs/training.md). The one
// program that links LibTorch; `monolss train ARGS` runs it.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>

#include <CLI/CLI.hpp>
#include <torch/torch.h>

#include "apps/cli/option_checks.h"
#include "apps/cli/run_command.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/run_paths.h"
#include "monolss/nn/train/data/train_config.h"
#include "monolss/nn/train/trainer.h"

namespace monolss::apps {
namespace {

using CommandRunner = std::function<int()>;

std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) { g_stop = true; }

struct TrainArgs {
  train::TrainRun run;
  std::string config;
  std::vector<std::string> overrides;
  int epochs = 0, batch_size = 0, threads = -1;
  bool print_config = false;
};

// Every id of a split has its image, calibration and label: checked before hours of training,
// not when the first epoch reaches the frame.
void CheckSplitHasItsFiles(const KittiRoot& root, const std::string& split, const std::string& option) {
  const std::vector<std::string> ids = root.ReadSplit(split);
  if (ids.empty()) throw Error(option + " " + root.SplitPath(split) + ": no ids");
  int missing = 0;
  std::string first;
  for (const std::string& id : ids) {
    for (const std::string& path : {root.ImagePath(id), root.CalibPath(id), root.LabelPath(id)}) {
      if (std::filesystem::exists(path)) continue;
      if (missing++ == 0) first = path;
    }
  }
  if (missing > 0) {
    throw Error(option + " " + root.SplitPath(split) + ": " + std::to_string(missing) +
                " file(s) of its ids are missing, e.g. " + first);
  }
}

int RunTrain(TrainArgs& a) {
  train::TrainConfig config = a.config.empty() ? train::TrainConfig{} : train::LoadTrainConfig(a.config);
  for (const std::string& o : a.overrides) train::ApplyOverride(o, &config);
  if (a.epochs > 0) config.max_epoch = a.epochs;
  if (a.batch_size > 0) config.batch_size = a.batch_size;
  if (a.threads >= 0) config.threads = a.threads;
  if (const std::string problem = config.Validate(); !problem.empty()) {
    throw Error("train config: " + problem);
  }
  if (a.print_config) {
    std::fputs(config.ToYaml().c_str(), stdout);
    return 0;
  }
  if (a.run.kitti_root.empty() || a.run.train_split.empty() ||
      (a.run.out_dir.empty() && a.run.dump_batch_dir.empty())) {
    throw Error("train: --kitti-root, --train-split and --out (or --dump-batch) are required");
  }
  // --resume and --config may well lie in --out (continuing a run): only the data is guarded.
  const KittiRoot root(a.run.kitti_root);
  RunPaths()
      .Input("the images of --kitti-root", root.ImageDir())
      .Input("the labels of --kitti-root", root.LabelDir())
      .Input("the calibrations of --kitti-root", root.CalibDir())
      .Input("--train-split", root.SplitPath(a.run.train_split))
      .Input("--val-split", a.run.val_split.empty() ? "" : root.SplitPath(a.run.val_split))
      .OutputDir("--out", a.run.out_dir)
      .OutputDir("--dump-batch", a.run.dump_batch_dir)
      .Check();
  CheckSplitHasItsFiles(root, a.run.train_split, "--train-split");
  if (!a.run.val_split.empty()) CheckSplitHasItsFiles(root, a.run.val_split, "--val-split");
  if (config.threads > 0) torch::set_num_threads(config.threads);  // the program's choice
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  a.run.stop = &g_stop;
  const train::TrainSummary s = train::Train(config, a.run);
  if (!a.run.dump_batch_dir.empty()) {
    std::fprintf(stderr, "wrote the first batch to %s\n", a.run.dump_batch_dir.c_str());
    return 0;
  }
  if (s.interrupted) {
    std::fprintf(stderr, "interrupted: state saved to %s (continue with --resume)\n", s.last_checkpoint.c_str());
    return 130;
  }
  std::fprintf(stderr, "trained %d epochs at %.2f images/s; last checkpoint %s\n", s.epochs_done,
               s.images_per_second, s.last_checkpoint.c_str());
  return 0;
}

CommandRunner SetupTrainCommand(CLI::App* command) {
  auto args = std::make_shared<TrainArgs>();
  command->add_option("--kitti-root", args->run.kitti_root, "KITTI root (training/image_2, calib, label_2, ImageSets)");
  command->add_option("--train-split", args->run.train_split, "Training split: a name in ROOT/ImageSets or a file");
  command->add_option("--val-split", args->run.val_split, "Validation split, evaluated every trainer.eval_frequency epochs");
  command->add_option("--out", args->run.out_dir, "Output directory (logs, curves, checkpoints)");
  command->add_option("--config", args->config, "YAML config laid out like the official kitti.yaml");
  command->add_option("--set", args->overrides, "Override a setting: section.key=value (repeatable)");
  command->add_option("--epochs", args->epochs, "Shortcut for trainer.max_epoch")->check(AtLeast(1));
  command->add_option("--batch-size", args->batch_size, "Shortcut for dataset.batch_size")->check(AtLeast(1));
  command->add_option("--threads", args->threads, "Shortcut for trainer.threads")->check(AtLeast(0));
  command->add_option("--resume", args->run.resume, "Continue from a checkpoint (ours or the official code's)");
  command->add_option("--init-weights", args->run.init_weights, "Start from these weights instead of the official init");
  command->add_option("--dump-batch", args->run.dump_batch_dir,
                      "Write the first training batch, augmented, with its targets drawn, to this directory and exit");
  command->add_flag("--print-config", args->print_config, "Print the effective config as YAML and exit");
  command->add_flag("--quiet", args->run.quiet, "No progress bars");
  return [args] { return RunTrain(*args); };
}

}  // namespace
}  // namespace monolss::apps

int main(int argc, char** argv) {
  CLI::App app{"monolss train: train MonoLSS (LSS, HTL, official losses and schedule; checkpoints in the official format)",
               "monolss train"};
  app.set_version_flag("--version", "monolss-train " MONOLSS_VERSION);
  const monolss::apps::CommandRunner run = monolss::apps::SetupTrainCommand(&app);
  int exit_code = 0;
  if (!monolss::apps::ParseCommandLine(app, argc, argv, &exit_code)) return exit_code;
  return monolss::apps::RunReportingErrors(run);
}
