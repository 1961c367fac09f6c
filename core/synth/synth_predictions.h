// Detector-like predictions for a KITTI root's ground truth, with a documented error model that
// resembles monocular detectors (docs/synthetic.md):
//   - depth error ~ bias(z) + sigma(z) * t, sigma and bias fitted to real MonoDLE predictions
//     (DepthErrorModel), t normal with 10% wide (3x) outliers; x, y follow along the viewing ray;
//   - 2D box sides jittered by 3% of the box height, dimensions by 5%, yaw by 0.08 rad with 4%
//     flipped by pi, 3% class confusions (Car/Van, Pedestrian/Cyclist);
//   - misses rising with occlusion, truncation and distance; ~0.6 false positives per frame;
//   - scores falling with the depth error relative to sigma(z);
//   - a predicted sigma correlated with the actual error, and 49 per-sample depths, sigmas and
//     selection probabilities whose most selected sample is the reported depth.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "monolss/core/calibration.h"
#include "monolss/core/eval/depth_error_model.h"
#include "monolss/core/detection.h"

namespace monolss::synth {

struct SynthPredictionOptions {
  uint64_t seed = 0;
  eval::DepthErrorModel depth;
  double false_positives_per_frame = 0.6;
  int num_threads = 0;
};

// Predictions for one frame; deterministic for (options.seed, frame_id).
std::vector<Detection> SynthesizeDetections(const std::vector<KittiObject>& ground_truth,
                                            const Calibration& calib, int width, int height,
                                            const std::string& frame_id,
                                            const SynthPredictionOptions& options);

struct SynthPredictionSummary {
  int frames = 0, detections = 0;
};

// For every id of the split: reads ROOT/training/{label_2,calib}, the image size from
// ROOT/training/image_sizes.txt (or the image), writes OUT/<id>.txt and OUT/<id>.json.
SynthPredictionSummary WriteSynthPredictions(const std::string& kitti_root,
                                             const std::string& split, const std::string& out_dir,
                                             const SynthPredictionOptions& options);

}  // namespace monolss::synth
