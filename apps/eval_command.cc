// monolss eval: the KITTI object evaluation over a ground-truth and a result directory.
#include <cstdio>
#include <memory>
#include <optional>

#include "apps/command.h"
#include "apps/option_checks.h"
#include "apps/eval_options_parsing.h"
#include "monolss/core/error.h"
#include "monolss/core/output_set.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/eval/eval_input.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/eval/pr_plot.h"
#include "monolss/core/split.h"

namespace monolss::apps {
namespace {

struct EvalArgs {
  std::string gt_dir, det_dir, kitti_root, split;
  std::string classes = "Car,Pedestrian,Cyclist";
  std::string overlaps = "official";
  int threads = 0;
  std::string json_path, stats_dir, plots_dir;
  bool missing_as_empty = false, lenient = false, quiet = false, overwrite = false;
};

int RunEval(const EvalArgs& args) {
  if (args.gt_dir.empty() == args.kitti_root.empty()) {
    throw Error("give exactly one of --gt-dir and --kitti-root");
  }
  std::string gt_dir = args.gt_dir;
  std::vector<std::string> ids;
  if (!args.kitti_root.empty()) {
    const KittiRoot root(args.kitti_root);
    gt_dir = root.LabelDir();
    ids = args.split.empty() ? ListLabelIds(gt_dir) : root.ReadSplit(args.split);
  } else {
    ids = args.split.empty() ? ListLabelIds(gt_dir) : ReadSplitFile(ResolveSplitPath(args.split));
  }
  if (ids.empty()) throw Error(gt_dir + ": no frames to evaluate");
  RunPaths()
      .Input("the ground truth", gt_dir)
      .Input("--det-dir", args.det_dir)
      .Input("--split", args.split.empty() ? "" : ResolveSplitPath(args.split, args.kitti_root))
      .OutputFile("--json", args.json_path)
      .OutputDir("--stats-dir", args.stats_dir)
      .OutputDir("--plots", args.plots_dir)
      .Check();
  std::optional<OutputSet> stats, plots;
  if (!args.stats_dir.empty()) stats.emplace("--stats-dir", args.stats_dir, "eval --stats-dir", args.overwrite);
  if (!args.plots_dir.empty()) plots.emplace("--plots", args.plots_dir, "eval --plots", args.overwrite);

  eval::EvalOptions options;
  options.classes = ParseEvalClasses(args.classes, args.overlaps);
  options.num_threads = args.threads;
  if (const std::string problem = options.Validate(); !problem.empty()) throw Error(problem);

  eval::EvalInputOptions input_options{args.missing_as_empty, args.lenient, args.threads};
  eval::EvalInputStats input_stats;
  const std::vector<eval::EvalFrame> frames =
      eval::LoadEvalFrames(gt_dir, args.det_dir, ids, input_options, &input_stats);
  if (input_stats.skipped_lines > 0) {
    std::fprintf(stderr, "monolss eval: skipped %d malformed line(s); first: %s\n",
                 input_stats.skipped_lines, input_stats.first_problem.c_str());
  }
  if (input_stats.missing_result_files > 0) {
    std::fprintf(stderr, "monolss eval: %d missing result file(s) read as empty\n",
                 input_stats.missing_result_files);
  }

  const eval::EvalResult result = eval::Evaluate(frames, options);
  if (!args.quiet) std::fputs(eval::FormatEvalTable(result).c_str(), stdout);
  if (!args.json_path.empty()) eval::WriteEvalJson(result, args.json_path);
  if (stats) {
    eval::WriteDevkitStats(result, stats->path());
    stats->Commit();
  }
  if (plots) {
    eval::WritePrecisionPlots(result, plots->path());
    plots->Commit();
  }
  return 0;
}

}  // namespace

CommandRunner SetupEvalCommand(CLI::App* command) {
  auto args = std::make_shared<EvalArgs>();
  command->footer(
      "Evaluate KITTI-format results (one <id>.txt per frame, 16 fields, score last) against "
      "ground truth with the official devkit's rules: 2D, AOS, BEV and 3D average precision, "
      "R40 and R11, Easy/Moderate/Hard. The frames are those of --split, or every label file "
      "of the ground-truth directory. --json is replaced atomically; --stats-dir and --plots appear "
      "complete or not at all (docs/data_safety.md).");
  command->add_option("--gt-dir", args->gt_dir, "Ground-truth label directory")
      ->check(CLI::ExistingDirectory);
  command->add_option("--kitti-root", args->kitti_root,
                      "KITTI root; ground truth from ROOT/training/label_2")
      ->check(CLI::ExistingDirectory);
  command->add_option("--det-dir", args->det_dir, "Result directory (<id>.txt files)")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--split", args->split,
                      "Split: a path to a file of ids, or with --kitti-root a name in "
                      "ROOT/ImageSets (e.g. val)");
  command->add_option("--classes", args->classes,
                      "Comma-separated classes: Car, Pedestrian, Cyclist, Van, Person_sitting, "
                      "Truck")
      ->capture_default_str();
  command->add_option("--overlaps", args->overlaps,
                      "Minimum overlaps: official (0.7/0.5/0.5), loose (BEV/3D 0.5/0.25/0.25), "
                      "'A,B,C' (2D,BEV,3D for all classes) or 'Car:A,B,C;Pedestrian:A,B,C'")
      ->capture_default_str();
  command->add_option("--threads", args->threads, "Worker threads (0: one per core)")
      ->check(AtLeast(0));
  command->add_option("--json", args->json_path, "Write every number (curves included) as JSON");
  command->add_option("--stats-dir", args->stats_dir,
                      "Write the devkit's stats_<class>_*.txt files into this directory");
  command->add_option("--plots", args->plots_dir,
                      "Write precision/recall curves as PNG into this directory");
  command->add_flag("--missing-as-empty", args->missing_as_empty,
                    "Treat a missing result file as a frame without detections");
  command->add_flag("--lenient", args->lenient, "Skip malformed lines (and report how many)");
  command->add_flag("--quiet", args->quiet, "Do not print the table");
  command->add_flag("--overwrite", args->overwrite,
                    "Write into --stats-dir/--plots even when they hold files this command did not "
                    "write (those are kept; files of the same name are replaced)");
  return [args] { return RunEval(*args); };
}

}  // namespace monolss::apps
