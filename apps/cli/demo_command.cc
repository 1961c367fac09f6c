// monolss demo: the embedded default job. Renders a small synthetic KITTI-format scene set,
// writes detector-like predictions (with depth sidecars) for its val split, refines them with
// the Ceres refiner and evaluates before and after like `monolss refine-eval`, with a picture.
#include <cstdio>
#include <memory>

#include "apps/cli/command.h"
#include "apps/cli/option_checks.h"
#include "monolss/apps/pipeline/demo.h"

namespace monolss::apps {
namespace {

int RunDemoCommand(const pipeline::DemoOptions& options) {
  std::fputs(pipeline::RunDemo(options).report.c_str(), stdout);
  return 0;
}

}  // namespace

CommandRunner SetupDemoCommand(CLI::App* command) {
  auto args = std::make_shared<pipeline::DemoOptions>();
  command->add_option("--out", args->out,
                      "Where to write the scenes, predictions and evaluation (default: a new /tmp "
                      "directory)")->check(NotEmpty());
  command->add_option("--frames", args->frames, "Number of frames")
      ->capture_default_str()
      ->check(InRange(4, 100000));
  command->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  command->add_option("--threads", args->threads, "Worker threads (0: one per core)")->check(AtLeast(0));
  command->add_flag("--overwrite", args->overwrite,
                    "Write into --out even when it holds files demo did not write (those are kept; "
                    "files of the same name are replaced)");
  return [args] { return RunDemoCommand(*args); };
}

}  // namespace monolss::apps
