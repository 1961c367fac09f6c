// monolss refine: joint Ceres refinement of KITTI-format detections, written as result files
// (the refinement pipeline, apps/pipeline/refinement.h).
#include <cstdio>
#include <memory>

#include "apps/cli/command.h"
#include "apps/cli/option_checks.h"
#include "apps/cli/refine_options.h"

namespace monolss::apps {
namespace {

struct RefineCommandArgs {
  RefineCommandOptions refine;
  bool quiet = false;
};

int RunRefine(const RefineCommandArgs& args) {
  const pipeline::Refinement result = pipeline::RunRefinement(args.refine.Refinement());
  if (!args.quiet) std::printf("monolss refine: %s\n", result.run.BriefReport().c_str());
  return 0;
}

}  // namespace

CommandRunner SetupRefineCommand(CLI::App* command) {
  auto args = std::make_shared<RefineCommandArgs>();
  command->footer(
      "Refines the 3D boxes of every frame of the split jointly: 2D box, depth (the sidecar's 49 "
      "samples when present), dimension and yaw priors, a shared ground plane and no overlap in "
      "bird's-eye view. 2D boxes and scores are kept. Writes OUT/<id>.txt and OUT/<id>.json, which "
      "appear together when the run completes (a rerun replaces the earlier set). "
      "See docs/refinement.md.");
  AddRefineOptions(command, &args->refine);
  command->add_option("--out", args->refine.refinement.out_dir, "Output directory")->required()->check(NotEmpty());
  command->add_flag("--quiet", args->quiet, "Do not print the summary");
  return [args] { return RunRefine(*args); };
}

}  // namespace monolss::apps
