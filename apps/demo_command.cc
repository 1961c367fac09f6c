// monolss demo: the embedded default job. Generates a small KITTI-format example (labels,
// calibrations, detector-like results) and evaluates it like `monolss eval`.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "apps/command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/eval_input.h"
#include "core/eval_report.h"
#include "core/evaluation.h"
#include "core/example_dataset.h"
#include "core/pr_plot.h"
#include "core/split.h"

namespace monolss::apps {
namespace {

struct DemoArgs {
  std::string out_dir;
  int frames = 60;
  unsigned seed = 2024;
};

int RunDemo(const DemoArgs& args) {
  std::string out = args.out_dir;
  if (out.empty()) {
    char pattern[] = "/tmp/monolss-demo-XXXXXX";
    if (::mkdtemp(pattern) == nullptr) throw Error("cannot create a temporary directory");
    out = pattern;
  }
  const ExampleDatasetPaths paths = WriteExampleDataset(out, {args.frames, args.seed});
  const std::vector<EvalFrame> frames = LoadEvalFrames(
      paths.root + "/training/label_2", paths.results_dir, ReadSplitFile(paths.split_path));
  const EvalResult result = Evaluate(frames);
  std::fputs(FormatEvalTable(result).c_str(), stdout);
  const std::string eval_dir = out + "/eval";
  EnsureDirectory(eval_dir);
  WriteFileAtomically(eval_dir + "/results.json", EvalResultToJson(result));
  WriteDevkitStats(result, eval_dir + "/stats");
  WritePrecisionPlots(result, eval_dir + "/plots");
  std::printf(
      "\nExample KITTI root: %s\nResults: %s\nJSON, devkit stats and plots: %s\n"
      "The same evaluation by hand:\n  monolss eval --kitti-root %s --split val --det-dir %s\n",
      paths.root.c_str(), paths.results_dir.c_str(), eval_dir.c_str(), paths.root.c_str(),
      paths.results_dir.c_str());
  return 0;
}

}  // namespace

CommandRunner SetupDemoCommand(CLI::App* command) {
  auto args = std::make_shared<DemoArgs>();
  command->add_option("--out", args->out_dir,
                      "Where to write the example and its evaluation (default: a new /tmp dir)");
  command->add_option("--frames", args->frames, "Number of frames")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  command->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  return [args] { return RunDemo(*args); };
}

}  // namespace monolss::apps
