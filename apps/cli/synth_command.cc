// monolss synth: synthetic KITTI-format data (the pipelines of apps/pipeline/synthetic.h).
// `synth scenes` writes a KITTI object root of rendered street scenes with exact labels;
// `synth predictions` writes detector-like results (with `monolss detect`'s sidecars) for a
// split; `synth fit-errors` fits the depth error model to real predictions.
#include <cstdio>
#include <memory>
#include <sstream>

#include "apps/cli/command.h"
#include "apps/cli/option_checks.h"
#include "monolss/apps/pipeline/synthetic.h"
#include "monolss/core/error.h"

namespace monolss::apps {
namespace {

struct ScenesArgs {
  pipeline::SceneSetOptions scenes;
  std::string size, classes = Joined(pipeline::SceneSetOptions().classes);  // parsed into scenes

  static std::string Joined(const std::vector<std::string>& names) {
    std::string text;
    for (const std::string& name : names) text += (text.empty() ? "" : ",") + name;
    return text;
  }
};

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  for (std::string part; std::getline(stream, part, ',');) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

int RunScenes(const ScenesArgs& args) {
  pipeline::SceneSetOptions options = args.scenes;
  options.classes = SplitList(args.classes);
  if (!args.size.empty()) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(args.size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x') {
      throw Error("--size '" + args.size + "': expected WIDTHxHEIGHT, e.g. 1242x375");
    }
    options.size = {w, h};
  }
  const synth::SynthDatasetSummary s = pipeline::RunSceneSet(options);
  std::printf("wrote %d frames (%d labelled objects, %d DontCare) to %s in %.2f s (%.1f frames/s)\n",
              s.frames, s.objects, s.dontcare, options.out.c_str(), s.seconds, s.frames / s.seconds);
  return 0;
}

int RunPredictions(const pipeline::PredictionSetOptions& options) {
  const synth::SynthPredictionSummary s = pipeline::RunPredictionSet(options);
  std::printf("wrote %d detections for %d frames to %s (KITTI .txt + .json sidecars)\n",
              s.detections, s.frames, options.out.c_str());
  return 0;
}

int RunFit(const pipeline::ErrorFitOptions& options) {
  const pipeline::ErrorFits fits = pipeline::RunErrorFit(options);
  std::printf("%s", eval::FormatDepthErrorFit(fits.fit).c_str());
  if (fits.compared) std::printf("\ncompared predictions:\n%s", eval::FormatDepthErrorFit(*fits.compared).c_str());
  return 0;
}

}  // namespace

CommandRunner SetupSynthCommand(CLI::App* command) {
  command->require_subcommand(1);
  CLI::App* scenes = command->add_subcommand(
      "scenes", "Render synthetic street scenes as a KITTI object root with exact labels");
  auto scenes_args = std::make_shared<ScenesArgs>();
  scenes->footer(
      "Writes OUT/training/{image_2,label_2,calib}/<id>, OUT/training/image_sizes.txt and "
      "OUT/ImageSets/{train,val,trainval}.txt as one set: it appears when complete, and a rerun "
      "replaces the earlier set. A directory holding other files is refused unless --overwrite.");
  scenes->add_option("--out", scenes_args->scenes.out, "Output KITTI root")->required()->check(NotEmpty());
  scenes->add_option("--frames", scenes_args->scenes.frames, "Number of frames")->capture_default_str()->check(InRange(1, 1000000));
  scenes->add_option("--seed", scenes_args->scenes.seed, "Random seed (same seed, same bytes)")
      ->capture_default_str();
  scenes->add_option("--first-id", scenes_args->scenes.first_id, "Id of the first frame")
      ->capture_default_str()
      ->check(InRange(0, 999999));
  scenes->add_option("--size", scenes_args->size,
                     "Image size WIDTHxHEIGHT for every frame (default: each KITTI camera's own)");
  scenes->add_option("--camera", scenes_args->scenes.camera,
                     "A camera of one's own, fx,fy,cx,cy in pixels (with --size; default: KITTI's four)");
  scenes->add_option("--sequence", scenes_args->scenes.sequence,
                     "Render short drives of N frames at 10 Hz (the same objects moving, the camera "
                     "driving): frame k is step k % N of drive k / N; 0: independent scenes")
      ->check(InRange(0, 10000));
  scenes->add_option("--video", scenes_args->scenes.video,
                     "Also write the frames as a video (.avi Motion-JPEG, .mp4, .mkv) at 10 frames/s");
  scenes->add_option("--classes", scenes_args->classes, "Classes to place")->capture_default_str();
  scenes->add_option("--threads", scenes_args->scenes.threads, "Worker threads (0: one per core)")->check(AtLeast(0));
  scenes->add_option("--preview", scenes_args->scenes.preview,
                     "Write a contact sheet PNG of the first frames with their labels drawn");
  scenes->add_flag("--overwrite", scenes_args->scenes.overwrite,
                   "Write into --out even when it holds files synth scenes did not write (those "
                   "are kept; files of the same name are replaced)");

  CLI::App* predictions = command->add_subcommand(
      "predictions", "Write detector-like predictions (KITTI results + sidecars) for a split");
  auto prediction_args = std::make_shared<pipeline::PredictionSetOptions>();
  predictions->footer(
      "Writes OUT/<id>.txt (KITTI results) and OUT/<id>.json (sidecars) for every id of the split, "
      "as one set: it appears when complete, and a rerun replaces the earlier set.");
  predictions->add_option("--kitti-root", prediction_args->kitti_root, "KITTI root")->required();
  predictions->add_option("--split", prediction_args->split, "Split name or file")->required();
  predictions->add_option("--out", prediction_args->out, "Output directory")->required()->check(NotEmpty());
  predictions->add_option("--seed", prediction_args->seed, "Random seed")->capture_default_str();
  predictions->add_option("--false-positives", prediction_args->false_positives,
                          "Mean false positives per frame")
      ->capture_default_str()
      ->check(InRange(0, 99));
  predictions->add_option("--threads", prediction_args->threads, "Worker threads (0: per core)")->check(AtLeast(0));
  predictions->add_flag("--overwrite", prediction_args->overwrite,
                        "Write into --out even when it holds files synth predictions did not write "
                        "(those are kept; files of the same name are replaced)");

  CLI::App* fit = command->add_subcommand(
      "fit-errors", "Fit the depth-error-vs-distance model to a detector's KITTI predictions");
  auto fit_args = std::make_shared<pipeline::ErrorFitOptions>();
  fit->add_option("--kitti-root", fit_args->kitti_root, "KITTI root with the ground truth")
      ->required();
  fit->add_option("--split", fit_args->split, "Split name or file")->required();
  fit->add_option("--det-dir", fit_args->det_dir, "The predictions")->required();
  fit->add_option("--class", fit_args->type, "Class to fit")->capture_default_str();
  fit->add_option("--plot", fit_args->plot, "Write the curve as PNG");
  fit->add_option("--compare-det-dir", fit_args->compare_det_dir,
                  "Second predictions to compare (e.g. synthetic ones)");
  fit->add_option("--compare-root", fit_args->compare_root, "Their KITTI root (default: same)");
  fit->add_option("--label", fit_args->label, "Legend of the predictions in the plot");
  fit->add_option("--compare-label", fit_args->compare_label, "Legend of the compared ones");
  fit->add_option("--compare-split", fit_args->compare_split, "Their split (default: same)");
  fit->add_flag("--overwrite", fit_args->overwrite, "Replace a --plot file that is not an earlier picture");

  return [=]() -> int {
    if (scenes->parsed()) return RunScenes(*scenes_args);
    if (predictions->parsed()) return RunPredictions(*prediction_args);
    if (fit->parsed()) return RunFit(*fit_args);
    return 2;
  };
}

}  // namespace monolss::apps
