#include "monolss/core/eval/eval_input.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <mutex>

#include "monolss/core/error.h"
#include "monolss/core/parallel.h"

namespace monolss::eval {

std::vector<EvalFrame> LoadEvalFrames(const std::string& gt_dir, const std::string& det_dir,
                                      const std::vector<std::string>& ids,
                                      const EvalInputOptions& options, EvalInputStats* stats) {
  for (const std::string& dir : {gt_dir, det_dir}) {
    if (!std::filesystem::is_directory(dir)) throw Error(dir + ": not a directory");
  }
  const int n = static_cast<int>(ids.size());
  std::vector<EvalFrame> frames(n);
  std::vector<char> missing(n, 0);
  std::vector<LabelReadStats> gt_stats(n), det_stats(n);

  ParallelFor(n, options.num_threads, [&](int i) {
    EvalFrame& frame = frames[i];
    frame.id = ids[i];
    LabelReadOptions gt_options{LabelFormat::kGroundTruth, options.lenient};
    frame.gt = ReadLabelFile(gt_dir + "/" + ids[i] + ".txt", gt_options, &gt_stats[i]);
    const std::string det_path = det_dir + "/" + ids[i] + ".txt";
    if (::access(det_path.c_str(), F_OK) != 0) {
      missing[i] = 1;
      return;
    }
    LabelReadOptions det_options{LabelFormat::kResult, options.lenient};
    frame.det = ReadLabelFile(det_path, det_options, &det_stats[i]);
  });

  EvalInputStats local;
  EvalInputStats& st = stats ? *stats : local;
  std::string missing_ids;
  for (int i = 0; i < n; ++i) {
    if (missing[i] && st.missing_result_files++ < 10) missing_ids += " " + ids[i];
    for (const LabelReadStats* s : {&gt_stats[i], &det_stats[i]}) {
      if (s->lines_skipped > 0 && st.first_problem.empty()) st.first_problem = s->first_problem;
      st.skipped_lines += s->lines_skipped;
    }
  }
  if (st.missing_result_files > 0 && !options.missing_as_empty) {
    throw Error(det_dir + ": " + std::to_string(st.missing_result_files) +
                " result file(s) missing, ids:" + missing_ids +
                (st.missing_result_files > 10 ? " ..." : "") +
                " (to count them as frames without detections: --missing-as-empty in `monolss eval`, "
                "missing_as_empty=True in Python)");
  }
  return frames;
}

}  // namespace monolss::eval
