#include "monolss/apps/pipeline/evaluation.h"

#include <strings.h>

#include <optional>

#include "monolss/core/error.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/pr_plot.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_file.h"
#include "monolss/core/output_set.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/split.h"

namespace monolss::pipeline {

std::vector<eval::EvalClass> ClassOverlaps::EvalClasses() const {
  if (set != "official" && set != "loose") {
    throw Error("--overlaps: expected official, loose or values, got '" + set + "'");
  }
  const eval::OverlapSet named = set == "loose" ? eval::OverlapSet::kLoose : eval::OverlapSet::kOfficial;
  std::vector<eval::EvalClass> result;
  for (const std::string& name : classes) {
    for (const eval::EvalClass& earlier : result) {
      if (strcasecmp(earlier.name.c_str(), name.c_str()) == 0) throw Error("--classes: '" + name + "' is given twice");
    }
    try {
      result.push_back(eval::MakeEvalClass(name, named));
    } catch (const Error& e) {
      throw Error(std::string("--classes: ") + e.what());
    }
    if (all) result.back().min_overlap = *all;
  }
  for (size_t i = 0; i < per_class.size(); ++i) {
    const std::string& name = per_class[i].first;
    for (size_t j = 0; j < i; ++j) {
      if (strcasecmp(per_class[j].first.c_str(), name.c_str()) == 0) {
        throw Error("--overlaps: class '" + name + "' is given twice");
      }
    }
    bool found = false;
    for (eval::EvalClass& c : result) {
      if (strcasecmp(c.name.c_str(), name.c_str()) == 0) c.min_overlap = per_class[i].second, found = true;
    }
    if (!found) throw Error("--overlaps: class '" + name + "' is not among --classes");
  }
  return result;
}

void EvaluationOptions::Validate() const {
  if (gt_dir.empty() == kitti_root.empty()) throw Error("give exactly one of --gt-dir and --kitti-root");
  if (det_dir.empty()) throw Error("--det-dir is required");
  if (ids && !split.empty()) throw Error("give the frames as ids or as a split, not both");
  if (threads < 0) throw Error("--threads: expected 0 (one per core) or more, got " + std::to_string(threads));
  eval::EvalOptions options;
  options.classes = classes.EvalClasses();
  if (const std::string problem = options.Validate(); !problem.empty()) throw Error(problem);
}

namespace {

std::vector<std::string> FrameIds(const EvaluationOptions& o, std::string* gt_dir) {
  *gt_dir = o.gt_dir;
  if (o.ids) return *o.ids;
  if (!o.kitti_root.empty()) {
    const KittiRoot root(o.kitti_root);
    *gt_dir = root.LabelDir();
    return o.split.empty() ? ListLabelIds(*gt_dir) : root.ReadSplit(o.split);
  }
  return o.split.empty() ? ListLabelIds(*gt_dir) : ReadSplitFile(ResolveSplitPath(o.split));
}

}  // namespace

Evaluation RunEvaluation(const EvaluationOptions& o) {
  o.Validate();
  std::string gt_dir;
  const std::vector<std::string> ids = FrameIds(o, &gt_dir);
  if (ids.empty()) throw Error(gt_dir + ": no frames to evaluate");
  RunPaths()
      .Input("the ground truth", gt_dir)
      .Input("--det-dir", o.det_dir)
      .Input("--split", o.split.empty() ? "" : ResolveSplitPath(o.split, o.kitti_root))
      .OutputFile("--json", o.json_path)
      .OutputDir("--stats-dir", o.stats_dir)
      .OutputDir("--plots", o.plots_dir)
      .Check();
  CheckReplaceable("--json", o.json_path, [](const std::string& b) { return IsJsonOfSchema(b, "monolss.eval/1"); },
                   o.overwrite);
  std::optional<OutputSet> stats, plots;
  if (!o.stats_dir.empty()) stats.emplace("--stats-dir", o.stats_dir, "eval --stats-dir", o.overwrite);
  if (!o.plots_dir.empty()) plots.emplace("--plots", o.plots_dir, "eval --plots", o.overwrite);

  eval::EvalOptions options;
  options.classes = o.classes.EvalClasses();
  options.num_threads = o.threads;
  const eval::EvalInputOptions input_options{o.missing_as_empty, o.lenient, o.threads};
  Evaluation evaluation;
  const std::vector<eval::EvalFrame> frames = eval::LoadEvalFrames(gt_dir, o.det_dir, ids, input_options, &evaluation.input);
  evaluation.result = eval::Evaluate(frames, options);
  if (!o.json_path.empty()) eval::WriteEvalJson(evaluation.result, o.json_path);
  if (stats) {
    eval::WriteDevkitStats(evaluation.result, stats->path());
    stats->Commit();
  }
  if (plots) {
    eval::WritePrecisionPlots(evaluation.result, plots->path());
    plots->Commit();
  }
  return evaluation;
}

}  // namespace monolss::pipeline
