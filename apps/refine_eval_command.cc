// monolss refine-eval: refine, then evaluate before and after with eval's engine; the
// side-by-side table, an optional per-term ablation and the depth error by distance.
#include <cstdio>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/command.h"
#include "apps/eval_options_parsing.h"
#include "apps/refine_inputs.h"
#include "apps/refine_report.h"
#include "monolss/core/atomic_file.h"
#include "monolss/core/eval/depth_error_model.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_set.h"
#include "monolss/core/parallel.h"
#include "monolss/core/eval/pr_plot.h"

namespace monolss::apps {
namespace {

struct RefineEvalArgs {
  RefineArgs refine;
  std::string classes = "Car,Pedestrian,Cyclist";
  std::string overlaps = "official";
  std::string out_dir, json_path, plots_dir;
  bool ablation = false, quiet = false;
};

// Detections are evaluated as `monolss refine` writes them, so that the table is what
// `monolss eval` gives on its output.
std::vector<eval::EvalFrame> MakeFrames(const std::vector<geometry::RefineInput>& inputs,
                                  const std::vector<std::vector<KittiObject>>& gt,
                                  const std::vector<std::vector<Detection>>& detections) {
  std::vector<eval::EvalFrame> frames(inputs.size());
  for (size_t i = 0; i < inputs.size(); ++i) {
    frames[i].id = inputs[i].id;
    frames[i].gt = gt[i];
    for (const Detection& d : detections[i]) {
      frames[i].det.push_back(AsWritten(d.object, kRefinedDecimals));
    }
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

int RunRefineEval(const RefineEvalArgs& args) {
  if (args.refine.kitti_root.empty()) throw Error("refine-eval needs --kitti-root and --split (it evaluates against the labels)");
  RunPaths paths;
  DeclareRefineInputs(args.refine, &paths);
  paths.OutputDir("--out", args.out_dir).OutputFile("--json", args.json_path).OutputDir("--plots", args.plots_dir).Check();
  const geometry::RefineOptions options = MakeRefineOptions(args.refine);
  std::optional<OutputSet> out, plots;
  if (!args.out_dir.empty()) out.emplace("--out", args.out_dir, "refine", args.refine.overwrite);
  if (!args.plots_dir.empty()) plots.emplace("--plots", args.plots_dir, "refine-eval --plots", args.refine.overwrite);
  eval::EvalOptions eval_options;
  eval_options.classes = ParseEvalClasses(args.classes, args.overlaps);
  eval_options.num_threads = args.refine.threads;

  const std::vector<geometry::RefineInput> inputs = LoadRefineInputs(args.refine);
  const KittiRoot root(args.refine.kitti_root);
  std::vector<std::vector<KittiObject>> gt(inputs.size());
  ParallelFor(static_cast<int>(inputs.size()), args.refine.threads,
              [&](int i) { gt[i] = ReadLabelFile(root.LabelPath(inputs[i].id)); });

  const geometry::Refiner refiner(options);
  const RefineRun run = RunRefiner(refiner, inputs, args.refine.sequence, WindowFor(args.refine));
  if (out) WriteRefined(out->path(), inputs, run);

  const std::vector<eval::EvalFrame> before_frames = MakeFrames(inputs, gt, InputDetections(inputs));
  const std::vector<eval::EvalFrame> after_frames = MakeFrames(inputs, gt, run.refined);
  const eval::EvalResult before = eval::Evaluate(before_frames, eval_options);
  const eval::EvalResult after = eval::Evaluate(after_frames, eval_options);

  std::string report = FormatSideBySide(before, after);
  nlohmann::json depth_json = nlohmann::json::object();
  for (const eval::ClassEvaluation& c : before.classes) {
    if (c.num_det == 0) continue;
    const auto mae_before = eval::DepthMaeByDistance(before_frames, c.spec.name);
    const auto mae_after = eval::DepthMaeByDistance(after_frames, c.spec.name);
    report += FormatDepthMae(c.spec.name, mae_before, mae_after);
    depth_json[c.spec.name] = DepthMaeJson(mae_before, mae_after);
  }
  report += "refinement: " + FormatRefineCounts(run, inputs.size()) + "\n";

  // Ablation on the first class with detections: every term switched off in turn.
  std::vector<AblationRow> ablation;
  size_t cls = 0;
  while (cls < before.classes.size() && before.classes[cls].num_det == 0) ++cls;
  if (args.ablation && cls < before.classes.size()) {
    ablation.push_back(MakeRow("no refinement", before, cls));
    ablation.push_back(MakeRow("all terms", after, cls));
    for (int t = 0; t < geometry::kNumRefineTerms; ++t) {
      const auto term = static_cast<geometry::RefineTerm>(t);
      if (!options.enabled(term)) continue;
      geometry::RefineOptions without = options;
      without.term(term).enabled = false;
      const RefineRun r = RunRefiner(geometry::Refiner(without), inputs, args.refine.sequence, WindowFor(args.refine));
      ablation.push_back(MakeRow(std::string("without ") + geometry::RefineTermName(term),
                                 eval::Evaluate(MakeFrames(inputs, gt, r.refined), eval_options), cls));
    }
    report += fmt::format("\nablation, {} AP R40{:>14}{:>24}\n", before.classes[cls].spec.name,
                          "BEV", "3D");
    report += fmt::format("{:<22}", "");
    for (int k = 0; k < 2; ++k) {
      for (const char* d : kDifficulties) report += fmt::format("{:>8}", d);
    }
    report += "\n";
    for (const AblationRow& row : ablation) {
      report += fmt::format("{:<22}", row.name);
      for (double v : row.bev) report += fmt::format("{:>8.2f}", v);
      for (double v : row.ap3d) report += fmt::format("{:>8.2f}", v);
      report += "\n";
    }
  }
  if (!args.quiet) std::fputs(report.c_str(), stdout);

  if (!args.json_path.empty()) {
    nlohmann::json doc = {{"schema", "monolss.refine_eval/1"},
                          {"num_frames", inputs.size()},
                          {"before", nlohmann::json::parse(eval::EvalResultToJson(before))},
                          {"after", nlohmann::json::parse(eval::EvalResultToJson(after))},
                          {"depth_mae", depth_json},
                          {"seconds", run.seconds}};
    nlohmann::json rows = nlohmann::json::array();
    for (const AblationRow& row : ablation) {
      rows.push_back({{"name", row.name}, {"bev_R40", row.bev}, {"3d_R40", row.ap3d}});
    }
    if (!ablation.empty()) doc["ablation"] = rows;
    WriteFileAtomically(args.json_path, doc.dump(1) + "\n");
  }
  if (plots) {
    eval::WritePrecisionPlots(before, plots->path() + "/before");
    eval::WritePrecisionPlots(after, plots->path() + "/refined");
    plots->Commit();
  }
  if (out) out->Commit();
  return 0;
}

}  // namespace

CommandRunner SetupRefineEvalCommand(CLI::App* command) {
  auto args = std::make_shared<RefineEvalArgs>();
  command->footer(
      "Refines the detections of the split (as `monolss refine`), evaluates them before and "
      "after against ROOT/training/label_2 with eval's engine, and prints the side-by-side AP "
      "table (R40), the depth error by distance, and with --ablation the effect of switching "
      "off each term in turn.");
  AddRefineOptions(command, &args->refine);
  command->add_option("--classes", args->classes, "Comma-separated classes to evaluate")
      ->capture_default_str();
  command->add_option("--overlaps", args->overlaps, "Minimum overlaps, as for eval")
      ->capture_default_str();
  command->add_option("--out", args->out_dir, "Also write the refined files here");
  command->add_option("--json", args->json_path, "Write both evaluations and the ablation as JSON");
  command->add_option("--plots", args->plots_dir,
                      "Write precision/recall curves into DIR/before and DIR/refined");
  command->add_flag("--ablation", args->ablation, "Also run with each term switched off in turn");
  command->add_flag("--quiet", args->quiet, "Do not print the tables");
  return [args] { return RunRefineEval(*args); };
}

}  // namespace monolss::apps
