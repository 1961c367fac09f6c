// monolss refine: joint Ceres refinement of KITTI-format detections, written as result files.
#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "apps/refine_inputs.h"
#include "monolss/core/output_set.h"

namespace monolss::apps {
namespace {

struct RefineCommandArgs {
  RefineArgs refine;
  std::string out_dir;
  bool quiet = false;
};

int RunRefine(const RefineCommandArgs& args) {
  RunPaths paths;
  DeclareRefineInputs(args.refine, &paths);
  paths.OutputDir("--out", args.out_dir).Check();
  const geometry::RefineOptions options = MakeRefineOptions(args.refine);
  OutputSet out("--out", args.out_dir, "refine", args.refine.overwrite);
  const std::vector<geometry::RefineInput> inputs = LoadRefineInputs(args.refine);
  const geometry::Refiner refiner(options);
  const RefineRun run = RunRefiner(refiner, inputs, args.refine.sequence, WindowFor(args.refine));
  WriteRefined(out.path(), inputs, run);
  out.Commit();
  if (!args.quiet) {
    std::printf("monolss refine: %s\n", FormatRefineCounts(run, inputs.size()).c_str());
  }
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
  command->add_option("--out", args->out_dir, "Output directory")->required();
  command->add_flag("--quiet", args->quiet, "Do not print the summary");
  return [args] { return RunRefine(*args); };
}

}  // namespace monolss::apps
