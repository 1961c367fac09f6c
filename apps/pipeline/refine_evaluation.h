// The pipeline under `monolss refine-eval`: a refinement of a KITTI split, evaluated before and
// after against its labels with the evaluation's engine; the side-by-side AP table, the depth
// error by distance, optionally an ablation (each term switched off in turn), and its outputs.
#pragma once

#include <string>

#include "monolss/apps/pipeline/evaluation.h"
#include "monolss/apps/pipeline/refinement.h"

namespace monolss::pipeline {

struct RefineEvaluationOptions {
  RefinementOptions refinement;  // needs a KITTI root; out_dir optional (the refined files)
  ClassOverlaps classes;
  std::string json_path;  // both evaluations, the depth errors and the ablation
  std::string plots_dir;  // precision/recall curves in DIR/before and DIR/refined
  bool ablation = false;

  // Throws Error for options that do not go together or are out of range.
  void Validate() const;
};

struct RefineEvaluation {
  Refinement refinement;
  eval::EvalResult before, after;
  std::string report;  // the tables `monolss refine-eval` prints
};

// Validates, checks outputs against inputs, refines, evaluates and writes. Throws Error.
RefineEvaluation RunRefineEvaluation(const RefineEvaluationOptions& options);

}  // namespace monolss::pipeline
