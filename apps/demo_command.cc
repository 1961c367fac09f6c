// monolss demo: the embedded default job. Renders a small synthetic KITTI-format scene set,
// writes detector-like predictions for its val split, and evaluates them like `monolss eval`.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "apps/command.h"
#include "core/error.h"
#include "core/eval_input.h"
#include "core/eval_report.h"
#include "core/evaluation.h"
#include "core/kitti_root.h"
#include "core/pr_plot.h"
#include "core/synth_dataset.h"
#include "core/synth_predictions.h"

namespace monolss::apps {
namespace {

struct DemoArgs {
  std::string out_dir;
  int frames = 200;
  uint64_t seed = 2024;
  int threads = 0;
};

int RunDemo(const DemoArgs& args) {
  std::string out = args.out_dir;
  if (out.empty()) {
    char pattern[] = "/tmp/monolss-demo-XXXXXX";
    if (::mkdtemp(pattern) == nullptr) throw Error("cannot create a temporary directory");
    out = pattern;
  }
  const std::string root = out + "/kitti", predictions = out + "/predictions";
  SynthDatasetOptions scenes;
  scenes.num_frames = args.frames;
  scenes.seed = args.seed;
  scenes.num_threads = args.threads;
  scenes.preview_path = out + "/preview.png";
  const SynthDatasetSummary summary = WriteSynthDataset(root, scenes);
  SynthPredictionOptions detector;
  detector.seed = args.seed;
  detector.num_threads = args.threads;
  WriteSynthPredictions(root, "val", predictions, detector);

  const KittiRoot kitti(root);
  EvalInputOptions input;
  input.num_threads = args.threads;
  const std::vector<EvalFrame> frames =
      LoadEvalFrames(kitti.LabelDir(), predictions, kitti.ReadSplit("val"), input);
  EvalOptions options;
  options.num_threads = args.threads;
  const EvalResult result = Evaluate(frames, options);
  std::printf("Synthetic KITTI scenes: %d frames (%d objects) in %.1f s; evaluating the val split\n\n",
              summary.frames, summary.objects, summary.seconds);
  std::fputs(FormatEvalTable(result).c_str(), stdout);
  const std::string eval_dir = out + "/eval";
  WriteEvalJson(result, eval_dir + "/results.json");
  WriteDevkitStats(result, eval_dir + "/stats");
  WritePrecisionPlots(result, eval_dir + "/plots");
  std::printf(
      "\nKITTI root: %s (preview: %s/preview.png)\nPredictions: %s\n"
      "JSON, devkit stats and plots: %s\n"
      "The same evaluation by hand:\n  monolss eval --kitti-root %s --split val --det-dir %s\n",
      root.c_str(), out.c_str(), predictions.c_str(), eval_dir.c_str(), root.c_str(),
      predictions.c_str());
  return 0;
}

}  // namespace

CommandRunner SetupDemoCommand(CLI::App* command) {
  auto args = std::make_shared<DemoArgs>();
  command->add_option("--out", args->out_dir,
                      "Where to write the scenes, predictions and evaluation (default: a new /tmp "
                      "directory)");
  command->add_option("--frames", args->frames, "Number of frames")
      ->capture_default_str()
      ->check(CLI::Range(4, 100000));
  command->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  command->add_option("--threads", args->threads, "Worker threads (0: one per core)");
  return [args] { return RunDemo(*args); };
}

}  // namespace monolss::apps
