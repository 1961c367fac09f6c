// Loading the frames of an evaluation: ground truth and result files for a list of ids.
#pragma once

#include <string>
#include <vector>

#include "monolss/core/eval/evaluation.h"

namespace monolss::eval {

struct EvalInputOptions {
  bool missing_as_empty = false;  // a missing result file means "no detections" (else an error)
  bool lenient = false;           // skip malformed lines (counted) instead of failing
  int num_threads = 0;
};

struct EvalInputStats {
  int missing_result_files = 0;
  int skipped_lines = 0;
  std::string first_problem;  // the first skipped line's message
};

// Reads GT_DIR/<id>.txt and DET_DIR/<id>.txt for every id. Throws Error naming the file, line
// and field of the first problem; missing result files are listed by id.
std::vector<EvalFrame> LoadEvalFrames(const std::string& gt_dir, const std::string& det_dir,
                                      const std::vector<std::string>& ids,
                                      const EvalInputOptions& options = {},
                                      EvalInputStats* stats = nullptr);

}  // namespace monolss::eval
