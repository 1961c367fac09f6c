#include "monolss/apps/pipeline/demo.h"

#include <cstdlib>

#include <fmt/format.h>

#include "monolss/apps/pipeline/internal/refine_report.h"
#include "monolss/apps/pipeline/refinement.h"
#include "monolss/core/error.h"
#include "monolss/core/eval/depth_error_model.h"
#include "monolss/core/eval/eval_input.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/eval/pr_plot.h"
#include "monolss/core/image_io.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/label_drawing.h"
#include "monolss/core/output_set.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/synth/synth_dataset.h"
#include "monolss/core/synth/synth_predictions.h"

namespace monolss::pipeline {

void DemoOptions::Validate() const {
  if (frames < 4 || frames > 100000) throw Error("--frames: expected 4..100000, got " + std::to_string(frames));
  if (threads < 0) throw Error("--threads: expected 0 (one per core) or more, got " + std::to_string(threads));
}

DemoResult RunDemo(const DemoOptions& args) {
  args.Validate();
  std::string target = args.out;
  if (target.empty()) {
    char pattern[] = "/tmp/monolss-demo-XXXXXX";
    if (::mkdtemp(pattern) == nullptr) throw Error("cannot create a temporary directory");
    target = pattern;
  }
  RunPaths().OutputDir("--out", target).Check();
  OutputSet set("--out", target, "demo", args.overwrite);
  const std::string out = set.path();
  const std::string root = out + "/kitti", predictions = out + "/predictions";
  synth::SynthDatasetOptions scenes;
  scenes.num_frames = args.frames;
  scenes.seed = args.seed;
  scenes.num_threads = args.threads;
  scenes.preview_path = out + "/preview.png";
  const synth::SynthDatasetSummary summary = synth::WriteSynthDataset(root, scenes);
  synth::SynthPredictionOptions detector;
  detector.seed = args.seed;
  detector.num_threads = args.threads;
  synth::WriteSynthPredictions(root, "val", predictions, detector);

  RefineFiles files;
  files.kitti_root = root;
  files.split = "val";
  files.det_dir = predictions;
  RefineSettings settings;
  settings.threads = args.threads;
  const std::vector<geometry::RefineInput> inputs = LoadRefineInputs(files, settings.threads);
  const RefineRun run = RefineFrames(geometry::Refiner(settings.RefinerOptions()), inputs, settings, true);
  const std::string refined_dir = out + "/refined";
  WriteRefined(refined_dir, inputs, run);

  const KittiRoot kitti(root);
  eval::EvalInputOptions input;
  input.num_threads = args.threads;
  const std::vector<std::string> ids = kitti.ReadSplit("val");
  const std::vector<eval::EvalFrame> before = eval::LoadEvalFrames(kitti.LabelDir(), predictions, ids, input);
  const std::vector<eval::EvalFrame> after = eval::LoadEvalFrames(kitti.LabelDir(), refined_dir, ids, input);
  eval::EvalOptions options;
  options.num_threads = args.threads;
  const eval::EvalResult before_result = eval::Evaluate(before, options);
  const eval::EvalResult after_result = eval::Evaluate(after, options);
  DemoResult result;
  result.report = fmt::format("Synthetic KITTI scenes: {} frames ({} objects) in {:.1f} s; val split: {} frames\n\n",
                              summary.frames, summary.objects, summary.seconds, ids.size());
  result.report += FormatSideBySide(before_result, after_result);
  result.report += FormatDepthMae("Car", eval::DepthMaeByDistance(before, "Car"), eval::DepthMaeByDistance(after, "Car"));
  result.report += "refinement: " + run.BriefReport() + "\n";
  const std::string eval_dir = out + "/eval";
  eval::WriteEvalJson(before_result, eval_dir + "/before.json");
  eval::WriteEvalJson(after_result, eval_dir + "/refined.json");
  eval::WritePrecisionPlots(after_result, eval_dir + "/plots");

  // Before/after on the first val frames with cars.
  std::vector<cv::Mat> panels;
  for (size_t i = 0; i < inputs.size() && panels.size() < 4; ++i) {
    if (inputs[i].detections.size() < 2) continue;
    const cv::Mat image = ReadImage(kitti.ImagePath(inputs[i].id));
    if (image.empty()) continue;
    std::vector<KittiObject> in_boxes, out_boxes;
    for (const Detection& d : inputs[i].detections) in_boxes.push_back(d.object);
    for (const Detection& d : run.refined[i]) out_boxes.push_back(d.object);
    panels.push_back(DrawRefinementComparison(image, inputs[i].P2, after[i].gt, in_boxes, out_boxes));
  }
  const std::string picture = out + "/refinement.jpg";
  if (!panels.empty()) WriteImage(picture, ContactSheet(panels, 900), 88);
  set.Commit();
  // The paths as they are now that the set is in place.
  const auto final_path = [&](const std::string& staged) { return target + staged.substr(out.size()); };
  result.report += fmt::format(
      "\nKITTI root: {} (preview: {}/preview.png)\nPredictions: {}, refined: {}\n"
      "Before/after picture: {}\nJSON and plots: {}\n"
      "The same by hand:\n  monolss refine-eval --kitti-root {} --split val --det-dir {} --ablation\n",
      final_path(root), target, final_path(predictions), final_path(refined_dir), final_path(picture),
      final_path(eval_dir), final_path(root), final_path(predictions));
  result.out = target;
  return result;
}

}  // namespace monolss::pipeline
