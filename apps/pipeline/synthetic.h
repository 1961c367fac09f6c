// The synthetic-data pipelines under `monolss synth` and Python's monolss.synth: a KITTI object
// root of rendered scenes (with its preview and video), detector-like predictions for a split,
// and the fit of the depth-error model to predictions.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "monolss/core/eval/depth_error_model.h"
#include "monolss/core/synth/synth_dataset.h"
#include "monolss/core/synth/synth_predictions.h"

namespace monolss::pipeline {

struct SceneSetOptions {
  std::string out;  // the KITTI root, written as one set
  int frames = 100;
  int first_id = 0;
  uint64_t seed = 0;
  int threads = 0;   // 0: one per core
  int sequence = 0;  // frames per recording (one camera, consecutive 0.1 s steps); 0: every frame its own
  std::vector<std::string> classes = {"Car", "Van", "Truck", "Pedestrian", "Cyclist"};
  // Every frame's width and height, 64..8192 pixels each; unset: each KITTI camera's own.
  std::optional<std::pair<int, int>> size;
  std::string camera;         // one's own camera "fx,fy,cx,cy" (with size)
  std::string preview;        // a contact sheet of the first frames (PNG or JPEG)
  std::string video;          // the frames as a video (.avi, .mp4, .mkv), for trying detect --video
  bool overwrite = false;     // also into a directory holding files this pipeline did not write

  // The core options. Throws Error for options out of range or that do not go together.
  synth::SynthDatasetOptions DatasetOptions() const;
};

synth::SynthDatasetSummary RunSceneSet(const SceneSetOptions& options);

struct PredictionSetOptions {
  std::string kitti_root, split;  // labels, calibrations and image sizes
  std::string out;                // <id>.txt + <id>.json, one set
  uint64_t seed = 0;
  int threads = 0;
  double false_positives = 0.6;  // per frame, 0..100
  bool overwrite = false;

  // Throws Error for options out of range.
  void Validate() const;
};

synth::SynthPredictionSummary RunPredictionSet(const PredictionSetOptions& options);

struct ErrorFitOptions {
  std::string kitti_root, split, det_dir;  // the predictions to fit the model to
  std::string type = "Car";                // a KITTI class
  std::string compare_root, compare_split, compare_det_dir;  // optional second predictions (root, split default to the first)
  std::string plot;                        // a PNG of both fits
  std::string label = "predictions", compare_label = "compared predictions";
  bool overwrite = false;  // replace a --plot file that is not an earlier picture
};

struct ErrorFits {
  eval::DepthErrorFit fit;
  std::optional<eval::DepthErrorFit> compared;
};

// Throws Error for an unknown class or one without ground truth in the split.
ErrorFits RunErrorFit(const ErrorFitOptions& options);

}  // namespace monolss::pipeline
