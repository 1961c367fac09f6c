// monolss eval: the KITTI object evaluation over a ground-truth and a result directory.
#include <cstdio>
#include <memory>

#include "apps/cli/command.h"
#include "apps/cli/eval_options_parsing.h"
#include "apps/cli/option_checks.h"
#include "monolss/apps/pipeline/evaluation.h"
#include "monolss/core/eval/eval_report.h"

namespace monolss::apps {
namespace {

struct EvalArgs {
  pipeline::EvaluationOptions evaluation;
  std::string classes = DefaultClassesText(), overlaps = DefaultOverlapsText();  // into evaluation.classes
  bool quiet = false;
};

int RunEval(const EvalArgs& args) {
  pipeline::EvaluationOptions options = args.evaluation;
  options.classes = ParseClassOverlaps(args.classes, args.overlaps);
  const pipeline::Evaluation evaluation = pipeline::RunEvaluation(options);
  const eval::EvalInputStats& input = evaluation.input;
  if (input.skipped_lines > 0) {
    std::fprintf(stderr, "monolss eval: skipped %d malformed line(s); first: %s\n", input.skipped_lines,
                 input.first_problem.c_str());
  }
  if (input.missing_result_files > 0) {
    std::fprintf(stderr, "monolss eval: %d missing result file(s) read as empty\n", input.missing_result_files);
  }
  if (!args.quiet) std::fputs(eval::FormatEvalTable(evaluation.result).c_str(), stdout);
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
  command->add_option("--gt-dir", args->evaluation.gt_dir, "Ground-truth label directory")
      ->check(CLI::ExistingDirectory);
  command->add_option("--kitti-root", args->evaluation.kitti_root,
                      "KITTI root; ground truth from ROOT/training/label_2")
      ->check(CLI::ExistingDirectory);
  command->add_option("--det-dir", args->evaluation.det_dir, "Result directory (<id>.txt files)")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--split", args->evaluation.split,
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
  command->add_option("--threads", args->evaluation.threads, "Worker threads (0: one per core)")
      ->check(AtLeast(0));
  command->add_option("--json", args->evaluation.json_path, "Write every number (curves included) as JSON")->check(NotEmpty());
  command->add_option("--stats-dir", args->evaluation.stats_dir,
                      "Write the devkit's stats_<class>_*.txt files into this directory")->check(NotEmpty());
  command->add_option("--plots", args->evaluation.plots_dir,
                      "Write precision/recall curves as PNG into this directory")->check(NotEmpty());
  command->add_flag("--missing-as-empty", args->evaluation.missing_as_empty,
                    "Treat a missing result file as a frame without detections");
  command->add_flag("--lenient", args->evaluation.lenient, "Skip malformed lines (and report how many)");
  command->add_flag("--quiet", args->quiet, "Do not print the table");
  command->add_flag("--overwrite", args->evaluation.overwrite,
                    "Write into --stats-dir/--plots even when they hold files this command did not "
                    "write (those are kept; files of the same name are replaced), and replace a --json file "
                    "that is not an earlier `monolss eval --json`");
  return [args] { return RunEval(*args); };
}

}  // namespace monolss::apps
