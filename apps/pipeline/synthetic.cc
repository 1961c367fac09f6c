#include "monolss/apps/pipeline/synthetic.h"

#include <algorithm>
#include <iterator>

#include "apps/video/file_kinds.h"
#include "apps/video/video_io.h"
#include "monolss/core/camera.h"
#include "monolss/core/error.h"
#include "monolss/core/eval/eval_input.h"
#include "monolss/core/image_io.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_file.h"
#include "monolss/core/output_set.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/split.h"

namespace monolss::pipeline {

synth::SynthDatasetOptions SceneSetOptions::DatasetOptions() const {
  synth::SynthDatasetOptions o;
  o.num_frames = frames;
  o.seed = seed;
  o.first_id = first_id;
  o.num_threads = threads;
  o.preview_path = preview;
  o.sequence_length = sequence;
  o.scene.classes = classes;
  if (size) {
    const auto [width, height] = *size;
    if (width < 64 || height < 64 || width > 8192 || height > 8192) {
      throw Error("--size '" + std::to_string(width) + "x" + std::to_string(height) +
                  "': width and height must be 64..8192 pixels");
    }
    o.scene.width = width;
    o.scene.height = height;
  }
  if (!camera.empty()) {
    if (!size) throw Error("--camera needs --size WIDTHxHEIGHT (the image its intrinsics belong to)");
    o.scene.camera = ParseIntrinsics(camera, "--camera");
    if (const std::string problem = o.scene.camera->Problem(size->first, size->second); !problem.empty()) {
      throw Error("--camera " + camera + ": " + problem);
    }
  }
  if (first_id < 0 || first_id + frames > 1000000) {
    throw Error("--first-id: the ids " + std::to_string(first_id) + ".." + std::to_string(first_id + frames - 1) +
                " must fit in 6 digits (0..999999)");
  }
  if (threads < 0) throw Error("--threads: expected 0 (one per core) or more, got " + std::to_string(threads));
  if (const std::string problem = o.Validate(); !problem.empty()) throw Error("--classes: " + problem);
  if (!video.empty() && !apps::IsVideoFileName(video)) throw Error("--video " + video + ": expected a .avi, .mp4 or .mkv name");
  return o;
}

synth::SynthDatasetSummary RunSceneSet(const SceneSetOptions& o) {
  const synth::SynthDatasetOptions options = o.DatasetOptions();
  RunPaths().OutputDir("--out", o.out).OutputFile("--preview", o.preview).OutputFile("--video", o.video).Check();
  CheckReplaceable("--preview", o.preview, IsPicture, o.overwrite);
  CheckReplaceable("--video", o.video, IsVideoFile, o.overwrite);
  OutputSet out("--out", o.out, "synth scenes", o.overwrite);
  const synth::SynthDatasetSummary summary = synth::WriteSynthDataset(out.path(), options);
  if (o.video.empty()) {
    out.Commit();
    return summary;
  }
  // The frames in id order at KITTI's 10 Hz, for trying `monolss detect --video`.
  apps::VideoFileOutput video(o.video, 1 / synth::kSequenceFrameSeconds);
  for (int i = 0; i < o.frames; ++i) {
    video.Add(ReadImage(out.path() + "/training/image_2/" + FormatFrameId(o.first_id + i) + ".png"));
  }
  out.Commit();
  video.Commit();
  return summary;
}

void PredictionSetOptions::Validate() const {
  if (!(false_positives >= 0 && false_positives < 100)) {
    throw Error("--false-positives: expected 0..100 per frame, got " + std::to_string(false_positives));
  }
  if (threads < 0) throw Error("--threads: expected 0 (one per core) or more, got " + std::to_string(threads));
}

synth::SynthPredictionSummary RunPredictionSet(const PredictionSetOptions& o) {
  o.Validate();
  const KittiRoot root(o.kitti_root);
  RunPaths()
      .Input("the labels of --kitti-root", root.LabelDir())
      .Input("the images of --kitti-root", root.ImageDir())
      .Input("the calibrations of --kitti-root", root.CalibDir())
      .Input("the image sizes of --kitti-root", root.ImageSizesPath())
      .Input("--split", root.SplitPath(o.split))
      .OutputDir("--out", o.out)
      .Check();
  synth::SynthPredictionOptions options;
  options.seed = o.seed;
  options.num_threads = o.threads;
  options.false_positives_per_frame = o.false_positives;
  OutputSet out("--out", o.out, "synth predictions", o.overwrite);
  const synth::SynthPredictionSummary summary = synth::WriteSynthPredictions(o.kitti_root, o.split, out.path(), options);
  out.Commit();
  return summary;
}

namespace {

eval::DepthErrorFit FitOn(const std::string& root_path, const std::string& split, const std::string& det_dir,
                          const std::string& type) {
  const KittiRoot root(root_path);
  eval::EvalInputOptions input;
  input.missing_as_empty = true;
  return eval::FitDepthErrors(eval::LoadEvalFrames(root.LabelDir(), det_dir, root.ReadSplit(split), input), type);
}

}  // namespace

ErrorFits RunErrorFit(const ErrorFitOptions& o) {
  RunPaths()
      .Input("the labels of --kitti-root", KittiRoot(o.kitti_root).LabelDir())
      .Input("--det-dir", o.det_dir)
      .Input("--compare-det-dir", o.compare_det_dir)
      .OutputFile("--plot", o.plot)
      .Check();
  CheckReplaceable("--plot", o.plot, IsPicture, o.overwrite);
  static const char* const kKittiClasses[] = {"Car", "Van", "Truck", "Pedestrian", "Person_sitting",
                                              "Cyclist", "Tram", "Misc"};
  if (std::find(std::begin(kKittiClasses), std::end(kKittiClasses), o.type) == std::end(kKittiClasses)) {
    throw Error("--class '" + o.type + "': not a KITTI class (Car, Van, Truck, Pedestrian, Person_sitting, "
                "Cyclist, Tram, Misc)");
  }
  ErrorFits fits;
  fits.fit = FitOn(o.kitti_root, o.split, o.det_dir, o.type);
  if (fits.fit.ground_truth == 0) {
    throw Error("--class " + o.type + ": the split has no ground-truth objects of this class to fit to");
  }
  if (!o.compare_det_dir.empty()) {
    fits.compared = FitOn(o.compare_root.empty() ? o.kitti_root : o.compare_root,
                          o.compare_split.empty() ? o.split : o.compare_split, o.compare_det_dir, o.type);
  }
  if (!o.plot.empty()) {
    eval::PlotDepthErrorFit(fits.fit, o.label, fits.compared ? &*fits.compared : nullptr, o.compare_label, o.plot);
  }
  return fits;
}

}  // namespace monolss::pipeline
