#include "monolss/apps/pipeline/refine_evaluation.h"

#include <array>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "monolss/apps/pipeline/internal/refine_report.h"
#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"
#include "monolss/core/eval/depth_error_model.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/pr_plot.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_file.h"
#include "monolss/core/output_set.h"
#include "monolss/core/parallel.h"

namespace monolss::pipeline {
namespace {

using Labels = std::vector<std::vector<KittiObject>>;

// Detections are evaluated as the refinement writes them, so that the table is what
// `monolss eval` gives on its output.
std::vector<eval::EvalFrame> MakeFrames(const std::vector<geometry::RefineInput>& inputs, const Labels& gt,
                                        const std::vector<std::vector<Detection>>& detections) {
  std::vector<eval::EvalFrame> frames(inputs.size());
  for (size_t i = 0; i < inputs.size(); ++i) {
    frames[i].id = inputs[i].id;
    frames[i].gt = gt[i];
    for (const Detection& d : detections[i]) frames[i].det.push_back(AsWritten(d.object, kRefinedDecimals));
  }
  return frames;
}

std::vector<std::vector<Detection>> InputDetections(const std::vector<geometry::RefineInput>& inputs) {
  std::vector<std::vector<Detection>> out;
  for (const auto& in : inputs) out.push_back(in.detections);
  return out;
}

struct AblationRow {
  std::string name;
  std::array<double, 3> bev{}, ap3d{};
};

AblationRow MakeRow(const std::string& name, const eval::EvalResult& r, size_t cls) {
  AblationRow row{name};
  row.bev = r.classes[cls].curves[static_cast<int>(eval::EvalCurve::kBev)].ap_r40;
  row.ap3d = r.classes[cls].curves[static_cast<int>(eval::EvalCurve::k3D)].ap_r40;
  return row;
}

// The first class with detections, each enabled term switched off in turn.
std::vector<AblationRow> Ablation(const RefineEvaluationOptions& o, const RefineEvaluation& r, const Labels& gt,
                                  const eval::EvalOptions& eval_options, size_t cls) {
  const std::vector<geometry::RefineInput>& inputs = r.refinement.inputs;
  const geometry::RefineOptions options = o.refinement.settings.RefinerOptions();
  std::vector<AblationRow> rows = {MakeRow("no refinement", r.before, cls), MakeRow("all terms", r.after, cls)};
  for (int t = 0; t < geometry::kNumRefineTerms; ++t) {
    const auto term = static_cast<geometry::RefineTerm>(t);
    if (!options.enabled(term)) continue;
    geometry::RefineOptions without = options;
    without.term(term).enabled = false;
    const RefineRun run = RefineFrames(geometry::Refiner(without), inputs, o.refinement.settings, true);
    rows.push_back(MakeRow(std::string("without ") + geometry::RefineTermName(term),
                           eval::Evaluate(MakeFrames(inputs, gt, run.refined), eval_options), cls));
  }
  return rows;
}

std::string FormatAblation(const std::string& class_name, const std::vector<AblationRow>& rows) {
  std::string report = fmt::format("\nablation, {} AP R40{:>14}{:>24}\n", class_name, "BEV", "3D");
  report += fmt::format("{:<22}", "");
  for (int k = 0; k < 2; ++k) {
    for (const char* d : kDifficulties) report += fmt::format("{:>8}", d);
  }
  report += "\n";
  for (const AblationRow& row : rows) {
    report += fmt::format("{:<22}", row.name);
    for (double v : row.bev) report += fmt::format("{:>8.2f}", v);
    for (double v : row.ap3d) report += fmt::format("{:>8.2f}", v);
    report += "\n";
  }
  return report;
}

void WriteJson(const std::string& path, const RefineEvaluation& r, const nlohmann::json& depth_json,
               const std::vector<AblationRow>& ablation) {
  nlohmann::json doc = {{"schema", "monolss.refine_eval/1"},
                        {"num_frames", r.refinement.inputs.size()},
                        {"before", nlohmann::json::parse(eval::EvalResultToJson(r.before))},
                        {"after", nlohmann::json::parse(eval::EvalResultToJson(r.after))},
                        {"depth_mae", depth_json},
                        {"seconds", r.refinement.run.seconds}};
  nlohmann::json rows = nlohmann::json::array();
  for (const AblationRow& row : ablation) rows.push_back({{"name", row.name}, {"bev_R40", row.bev}, {"3d_R40", row.ap3d}});
  if (!ablation.empty()) doc["ablation"] = rows;
  WriteFileAtomically(path, doc.dump(1) + "\n");
}

}  // namespace

void RefineEvaluationOptions::Validate() const {
  if (refinement.files.kitti_root.empty()) {
    throw Error("refine-eval needs --kitti-root and --split (it evaluates against the labels)");
  }
  refinement.Validate();
  classes.EvalClasses();
}

RefineEvaluation RunRefineEvaluation(const RefineEvaluationOptions& o) {
  o.Validate();
  const RefinementOptions& refinement = o.refinement;
  RunPaths paths;
  refinement.files.Declare(&paths);
  paths.OutputDir("--out", refinement.out_dir).OutputFile("--json", o.json_path).OutputDir("--plots", o.plots_dir).Check();
  CheckReplaceable("--json", o.json_path,
                   [](const std::string& b) { return IsJsonOfSchema(b, "monolss.refine_eval/1"); }, refinement.overwrite);
  const geometry::Refiner refiner(refinement.settings.RefinerOptions());
  std::optional<OutputSet> out, plots;
  if (!refinement.out_dir.empty()) out.emplace("--out", refinement.out_dir, "refine", refinement.overwrite);
  if (!o.plots_dir.empty()) plots.emplace("--plots", o.plots_dir, "refine-eval --plots", refinement.overwrite);
  eval::EvalOptions eval_options;
  eval_options.classes = o.classes.EvalClasses();
  eval_options.num_threads = refinement.settings.threads;

  RefineEvaluation r;
  const std::vector<geometry::RefineInput>& inputs = r.refinement.inputs = LoadRefineInputs(refinement.files, refinement.settings.threads);
  const KittiRoot root(refinement.files.kitti_root);
  Labels gt(inputs.size());
  ParallelFor(static_cast<int>(inputs.size()), refinement.settings.threads,
              [&](int i) { gt[i] = ReadLabelFile(root.LabelPath(inputs[i].id)); });
  r.refinement.run = RefineFrames(refiner, inputs, refinement.settings, true);
  if (out) WriteRefined(out->path(), inputs, r.refinement.run);

  const std::vector<eval::EvalFrame> before_frames = MakeFrames(inputs, gt, InputDetections(inputs));
  const std::vector<eval::EvalFrame> after_frames = MakeFrames(inputs, gt, r.refinement.run.refined);
  r.before = eval::Evaluate(before_frames, eval_options);
  r.after = eval::Evaluate(after_frames, eval_options);

  r.report = FormatSideBySide(r.before, r.after);
  nlohmann::json depth_json = nlohmann::json::object();
  for (const eval::ClassEvaluation& c : r.before.classes) {
    if (c.num_det == 0) continue;
    const auto mae_before = eval::DepthMaeByDistance(before_frames, c.spec.name);
    const auto mae_after = eval::DepthMaeByDistance(after_frames, c.spec.name);
    r.report += FormatDepthMae(c.spec.name, mae_before, mae_after);
    depth_json[c.spec.name] = DepthMaeJson(mae_before, mae_after);
  }
  r.report += "refinement: " + r.refinement.run.BriefReport() + "\n";

  std::vector<AblationRow> ablation;
  size_t cls = 0;
  while (cls < r.before.classes.size() && r.before.classes[cls].num_det == 0) ++cls;
  if (o.ablation && cls < r.before.classes.size()) {
    ablation = Ablation(o, r, gt, eval_options, cls);
    r.report += FormatAblation(r.before.classes[cls].spec.name, ablation);
  }
  if (!o.json_path.empty()) WriteJson(o.json_path, r, depth_json, ablation);
  if (plots) {
    eval::WritePrecisionPlots(r.before, plots->path() + "/before");
    eval::WritePrecisionPlots(r.after, plots->path() + "/refined");
    plots->Commit();
  }
  if (out) out->Commit();
  return r;
}

}  // namespace monolss::pipeline
