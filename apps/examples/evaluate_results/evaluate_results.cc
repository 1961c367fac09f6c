// Evaluates a directory of KITTI result files (<id>.txt) against the ground truth with the
// official devkit's rules, and prints the table `monolss eval` prints.
#include <cstdio>

#include "monolss/core/error.h"
#include "monolss/core/eval/eval_input.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/split.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s LABEL_DIR RESULT_DIR SPLIT_FILE\n", argv[0]);
    return 2;
  }
  try {
    const std::vector<std::string> ids = monolss::ReadSplitFile(argv[3]);
    const std::vector<monolss::eval::EvalFrame> frames = monolss::eval::LoadEvalFrames(argv[1], argv[2], ids);
    const monolss::eval::EvalResult result = monolss::eval::Evaluate(frames);
    std::fputs(monolss::eval::FormatEvalTable(result).c_str(), stdout);
    for (const monolss::eval::ClassEvaluation& c : result.classes) {
      const auto& curve = c.curves[static_cast<int>(monolss::eval::EvalCurve::k3D)];
      std::printf("%s 3D R40 moderate: %.4f\n", c.spec.name.c_str(), curve.ap_r40[1]);
    }
  } catch (const monolss::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
