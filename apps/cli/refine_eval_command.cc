// monolss refine-eval: refine, then evaluate before and after with eval's engine; the
// side-by-side table, an optional per-term ablation and the depth error by distance (the
// pipeline of apps/pipeline/refine_evaluation.h).
#include <cstdio>
#include <memory>

#include "apps/cli/command.h"
#include "apps/cli/option_checks.h"
#include "apps/cli/eval_options_parsing.h"
#include "apps/cli/refine_options.h"
#include "monolss/apps/pipeline/refine_evaluation.h"

namespace monolss::apps {
namespace {

struct RefineEvalArgs {
  RefineCommandOptions refine;
  pipeline::RefineEvaluationOptions evaluation;  // refinement and classes: from the two below
  std::string classes = DefaultClassesText(), overlaps = DefaultOverlapsText();
  bool quiet = false;
};

int RunRefineEval(const RefineEvalArgs& args) {
  pipeline::RefineEvaluationOptions options = args.evaluation;
  options.refinement = args.refine.Refinement();
  options.classes = ParseClassOverlaps(args.classes, args.overlaps);
  const pipeline::RefineEvaluation result = pipeline::RunRefineEvaluation(options);
  if (!args.quiet) std::fputs(result.report.c_str(), stdout);
  return 0;
}

}  // namespace

CommandRunner SetupRefineEvalCommand(CLI::App* command) {
  auto args = std::make_shared<RefineEvalArgs>();
  command->footer(
      "Refines the detections of the split (as `monolss refine`), evaluates them before and "
      "after against ROOT/training/label_2 with eval's engine, and prints the side-by-side AP "
      "table (R40), the depth error by distance, and with --ablation the effect of switching "
      "off each term in turn.");
  AddRefineOptions(command, &args->refine);
  command->add_option("--classes", args->classes, "Comma-separated classes to evaluate")
      ->capture_default_str();
  command->add_option("--overlaps", args->overlaps, "Minimum overlaps, as for eval")
      ->capture_default_str();
  command->add_option("--out", args->refine.refinement.out_dir, "Also write the refined files here")->check(NotEmpty());
  command->add_option("--json", args->evaluation.json_path, "Write both evaluations and the ablation as JSON")->check(NotEmpty());
  command->add_option("--plots", args->evaluation.plots_dir,
                      "Write precision/recall curves into DIR/before and DIR/refined")->check(NotEmpty());
  command->add_flag("--ablation", args->evaluation.ablation, "Also run with each term switched off in turn");
  command->add_flag("--quiet", args->quiet, "Do not print the tables");
  return [args] { return RunRefineEval(*args); };
}

}  // namespace monolss::apps
