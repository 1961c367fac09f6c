// The options `monolss refine` and `monolss refine-eval` share, bound one to one to the
// refinement pipeline's (apps/pipeline/refinement.h), which decides every default.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "monolss/apps/pipeline/refinement.h"

namespace monolss::apps {

struct RefineCommandOptions {
  pipeline::RefinementOptions refinement;  // out_dir: each command's own --out
  std::vector<std::string> sigmas;         // --sigma TERM=VALUE, parsed by Refinement()
  bool no_depth_samples = false;

  // The pipeline's options. Throws Error for a malformed --sigma.
  pipeline::RefinementOptions Refinement() const;
};

void AddRefineOptions(CLI::App* command, RefineCommandOptions* options);

}  // namespace monolss::apps
