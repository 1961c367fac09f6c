// monolss demo: the embedded default job. Renders a small synthetic KITTI-format scene set,
// writes detector-like predictions (with depth sidecars) for its val split, refines them with
// the Ceres refiner and evaluates before and after like `monolss refine-eval`, with a picture.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "apps/cli/command.h"
#include "apps/cli/option_checks.h"
#include "monolss/apps/pipeline/refinement.h"
#include "monolss/apps/pipeline/internal/refine_report.h"
#include "monolss/core/image_io.h"
#include "monolss/core/label_drawing.h"
#include "monolss/core/error.h"
#include "monolss/core/eval/eval_input.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_set.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/eval/depth_error_model.h"
#include "monolss/core/eval/pr_plot.h"
#include "monolss/core/synth/synth_dataset.h"
#include "monolss/core/synth/synth_predictions.h"

namespace monolss::apps {
namespace {

struct DemoArgs {
  std::string out_dir;
  int frames = 200;
  uint64_t seed = 2024;
  int threads = 0;
  bool overwrite = false;
};

int RunDemo(const DemoArgs& args) {
  std::string target = args.out_dir;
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

  pipeline::RefineFiles files;
  files.kitti_root = root;
  files.split = "val";
  files.det_dir = predictions;
  pipeline::RefineSettings settings;
  settings.threads = args.threads;
  const std::vector<geometry::RefineInput> inputs = pipeline::LoadRefineInputs(files, settings.threads);
  const pipeline::RefineRun run =
      pipeline::RefineFrames(geometry::Refiner(settings.RefinerOptions()), inputs, settings, true);
  const std::string refined_dir = out + "/refined";
  pipeline::WriteRefined(refined_dir, inputs, run);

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
  std::printf("Synthetic KITTI scenes: %d frames (%d objects) in %.1f s; val split: %zu frames\n\n",
              summary.frames, summary.objects, summary.seconds, ids.size());
  std::fputs(pipeline::FormatSideBySide(before_result, after_result).c_str(), stdout);
  std::fputs(pipeline::FormatDepthMae("Car", eval::DepthMaeByDistance(before, "Car"), eval::DepthMaeByDistance(after, "Car"))
                 .c_str(),
             stdout);
  std::printf("refinement: %s\n", run.BriefReport().c_str());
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
  std::printf(
      "\nKITTI root: %s (preview: %s/preview.png)\nPredictions: %s, refined: %s\n"
      "Before/after picture: %s\nJSON and plots: %s\n"
      "The same by hand:\n  monolss refine-eval --kitti-root %s --split val --det-dir %s --ablation\n",
      final_path(root).c_str(), target.c_str(), final_path(predictions).c_str(),
      final_path(refined_dir).c_str(), final_path(picture).c_str(), final_path(eval_dir).c_str(),
      final_path(root).c_str(), final_path(predictions).c_str());
  return 0;
}

}  // namespace

CommandRunner SetupDemoCommand(CLI::App* command) {
  auto args = std::make_shared<DemoArgs>();
  command->add_option("--out", args->out_dir,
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
  return [args] { return RunDemo(*args); };
}

}  // namespace monolss::apps
