// monolss synth: synthetic KITTI-format data. `synth scenes` writes a KITTI object root of
// rendered street scenes with exact labels; `synth predictions` writes detector-like results
// (with `monolss detect`'s sidecars) for a split; `synth fit-errors` fits the depth error model
// to real predictions.
#include <algorithm>
#include <cstdio>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>

#include "apps/cli/command.h"
#include "apps/cli/option_checks.h"
#include "apps/video/file_kinds.h"
#include "apps/video/video_io.h"
#include "monolss/core/image_io.h"
#include "monolss/core/split.h"
#include "monolss/core/camera.h"
#include "monolss/core/error.h"
#include "monolss/core/output_set.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/eval/depth_error_model.h"
#include "monolss/core/eval/eval_input.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/synth/synth_dataset.h"
#include "monolss/core/synth/synth_predictions.h"

namespace monolss::apps {
namespace {

struct ScenesArgs {
  std::string out, size, camera, classes = "Car,Van,Truck,Pedestrian,Cyclist", preview, video;
  int frames = 100, first_id = 0, threads = 0, sequence = 0;
  uint64_t seed = 0;
  bool overwrite = false;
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
  synth::SynthDatasetOptions options;
  options.num_frames = args.frames;
  options.seed = args.seed;
  options.first_id = args.first_id;
  options.num_threads = args.threads;
  options.preview_path = args.preview;
  options.scene.classes = SplitList(args.classes);
  if (!args.size.empty()) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(args.size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x') {
      throw Error("--size '" + args.size + "': expected WIDTHxHEIGHT, e.g. 1242x375");
    }
    if (w < 64 || h < 64 || w > 8192 || h > 8192) {
      throw Error("--size '" + args.size + "': width and height must be 64..8192 pixels");
    }
    options.scene.width = w;
    options.scene.height = h;
  }
  if (!args.camera.empty()) {
    if (args.size.empty()) throw Error("--camera needs --size WIDTHxHEIGHT (the image its intrinsics belong to)");
    options.scene.camera = ParseIntrinsics(args.camera, "--camera");
    if (const std::string problem = options.scene.camera->Problem(options.scene.width, options.scene.height);
        !problem.empty()) {
      throw Error("--camera " + args.camera + ": " + problem);
    }
  }
  options.sequence_length = args.sequence;
  if (args.first_id < 0 || args.first_id + args.frames > 1000000) {
    throw Error("--first-id: the ids " + std::to_string(args.first_id) + ".." +
                std::to_string(args.first_id + args.frames - 1) + " must fit in 6 digits (0..999999)");
  }
  if (const std::string problem = options.Validate(); !problem.empty()) throw Error("--classes: " + problem);
  if (!args.video.empty() && !IsVideoFileName(args.video)) throw Error("--video " + args.video + ": expected a .avi, .mp4 or .mkv name");
  RunPaths().OutputDir("--out", args.out).OutputFile("--preview", args.preview).OutputFile("--video", args.video).Check();
  OutputSet out("--out", args.out, "synth scenes", args.overwrite);
  const synth::SynthDatasetSummary s = synth::WriteSynthDataset(out.path(), options);
  if (!args.video.empty()) {
    // The frames in id order at KITTI's 10 Hz, for trying `monolss detect --video`.
    VideoFileOutput video(args.video, 1 / synth::kSequenceFrameSeconds);
    for (int i = 0; i < args.frames; ++i) {
      video.Add(ReadImage(out.path() + "/training/image_2/" + FormatFrameId(args.first_id + i) + ".png"));
    }
    out.Commit();
    video.Commit();
  } else {
    out.Commit();
  }
  std::printf("wrote %d frames (%d labelled objects, %d DontCare) to %s in %.2f s (%.1f frames/s)\n",
              s.frames, s.objects, s.dontcare, args.out.c_str(), s.seconds, s.frames / s.seconds);
  return 0;
}

struct PredictionArgs {
  std::string kitti_root, split, out;
  uint64_t seed = 0;
  int threads = 0;
  double false_positives = 0.6;
  bool overwrite = false;
};

int RunPredictions(const PredictionArgs& args) {
  synth::SynthPredictionOptions options;
  options.seed = args.seed;
  options.num_threads = args.threads;
  options.false_positives_per_frame = args.false_positives;
  const KittiRoot root(args.kitti_root);
  RunPaths()
      .Input("the labels of --kitti-root", root.LabelDir())
      .Input("the images of --kitti-root", root.ImageDir())
      .Input("the calibrations of --kitti-root", root.CalibDir())
      .Input("the image sizes of --kitti-root", root.ImageSizesPath())
      .Input("--split", root.SplitPath(args.split))
      .OutputDir("--out", args.out)
      .Check();
  OutputSet out("--out", args.out, "synth predictions", args.overwrite);
  const synth::SynthPredictionSummary s =
      synth::WriteSynthPredictions(args.kitti_root, args.split, out.path(), options);
  out.Commit();
  std::printf("wrote %d detections for %d frames to %s (KITTI .txt + .json sidecars)\n",
              s.detections, s.frames, args.out.c_str());
  return 0;
}

struct FitArgs {
  std::string kitti_root, split, det_dir, type = "Car", plot;
  std::string label = "predictions", compare_label = "compared predictions";
  std::string compare_root, compare_split, compare_det_dir;
};

eval::DepthErrorFit FitOn(const std::string& root_path, const std::string& split,
                    const std::string& det_dir, const std::string& type) {
  const KittiRoot root(root_path);
  eval::EvalInputOptions input;
  input.missing_as_empty = true;
  return eval::FitDepthErrors(eval::LoadEvalFrames(root.LabelDir(), det_dir, root.ReadSplit(split), input),
                        type);
}

int RunFit(const FitArgs& args) {
  RunPaths()
      .Input("the labels of --kitti-root", KittiRoot(args.kitti_root).LabelDir())
      .Input("--det-dir", args.det_dir)
      .Input("--compare-det-dir", args.compare_det_dir)
      .OutputFile("--plot", args.plot)
      .Check();
  static const char* const kKittiClasses[] = {"Car", "Van", "Truck", "Pedestrian", "Person_sitting",
                                              "Cyclist", "Tram", "Misc"};
  if (std::find(std::begin(kKittiClasses), std::end(kKittiClasses), args.type) == std::end(kKittiClasses)) {
    throw Error("--class '" + args.type + "': not a KITTI class (Car, Van, Truck, Pedestrian, Person_sitting, "
                "Cyclist, Tram, Misc)");
  }
  const eval::DepthErrorFit fit = FitOn(args.kitti_root, args.split, args.det_dir, args.type);
  if (fit.ground_truth == 0) {
    throw Error("--class " + args.type + ": the split has no ground-truth objects of this class to fit to");
  }
  std::printf("%s", eval::FormatDepthErrorFit(fit).c_str());
  std::optional<eval::DepthErrorFit> other;
  if (!args.compare_det_dir.empty()) {
    other = FitOn(args.compare_root.empty() ? args.kitti_root : args.compare_root,
                  args.compare_split.empty() ? args.split : args.compare_split,
                  args.compare_det_dir, args.type);
    std::printf("\ncompared predictions:\n%s", eval::FormatDepthErrorFit(*other).c_str());
  }
  if (!args.plot.empty()) {
    eval::PlotDepthErrorFit(fit, args.label, other ? &*other : nullptr, args.compare_label, args.plot);
  }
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
  scenes->add_option("--out", scenes_args->out, "Output KITTI root")->required()->check(NotEmpty());
  scenes->add_option("--frames", scenes_args->frames, "Number of frames")->capture_default_str()->check(InRange(1, 1000000));
  scenes->add_option("--seed", scenes_args->seed, "Random seed (same seed, same bytes)")
      ->capture_default_str();
  scenes->add_option("--first-id", scenes_args->first_id, "Id of the first frame")
      ->capture_default_str()
      ->check(InRange(0, 999999));
  scenes->add_option("--size", scenes_args->size,
                     "Image size WIDTHxHEIGHT for every frame (default: each KITTI camera's own)");
  scenes->add_option("--camera", scenes_args->camera,
                     "A camera of one's own, fx,fy,cx,cy in pixels (with --size; default: KITTI's four)");
  scenes->add_option("--sequence", scenes_args->sequence,
                     "Render short drives of N frames at 10 Hz (the same objects moving, the camera "
                     "driving): frame k is step k % N of drive k / N; 0: independent scenes")
      ->check(InRange(0, 10000));
  scenes->add_option("--video", scenes_args->video,
                     "Also write the frames as a video (.avi Motion-JPEG, .mp4, .mkv) at 10 frames/s");
  scenes->add_option("--classes", scenes_args->classes, "Classes to place")->capture_default_str();
  scenes->add_option("--threads", scenes_args->threads, "Worker threads (0: one per core)")->check(AtLeast(0));
  scenes->add_option("--preview", scenes_args->preview,
                     "Write a contact sheet PNG of the first frames with their labels drawn");
  scenes->add_flag("--overwrite", scenes_args->overwrite,
                   "Write into --out even when it holds files synth scenes did not write (those "
                   "are kept; files of the same name are replaced)");

  CLI::App* predictions = command->add_subcommand(
      "predictions", "Write detector-like predictions (KITTI results + sidecars) for a split");
  auto prediction_args = std::make_shared<PredictionArgs>();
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
  auto fit_args = std::make_shared<FitArgs>();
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

  return [=]() -> int {
    if (scenes->parsed()) return RunScenes(*scenes_args);
    if (predictions->parsed()) return RunPredictions(*prediction_args);
    if (fit->parsed()) return RunFit(*fit_args);
    return 2;
  };
}

}  // namespace monolss::apps
