// What `monolss refine` and `monolss refine-eval` share: their options, reading the frames to
// refine (detections, sidecars, calibrations, image sizes), running the refiner per image or per
// recording, and writing the refined files.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "monolss/core/run_paths.h"
#include "monolss/geometry/refiner.h"

namespace monolss::apps {

struct RefineArgs {
  std::string kitti_root, split, det_dir, sidecar_dir, image_sizes;
  int threads = 1;
  bool sequence = false;
  int window = -1;  // with sequence: frames per ground plane (0: the whole recording; -1: WindowFor)
  std::vector<std::string> enable, disable;  // term names
  std::vector<std::string> sigmas;   // "term=value"
  std::string loss = "cauchy";
  double loss_scale = 1.0;
  int max_iterations = 0;  // 0: 100 per image, 1000 with sequence
  bool no_depth_samples = false;
  double depth_sigma_scale = 1;
  bool overwrite = false;  // write into output directories that hold files monolss did not write
};

// The files and directories a refinement reads (for RunPaths: outputs must stay apart).
void DeclareRefineInputs(const RefineArgs& args, RunPaths* paths);

// The frames per ground plane of --sequence: --window, by default 30 (3 s at 10 Hz; measured in
// docs/cameras.md) for one's own video or images and the whole recording for a KITTI root.
inline int WindowFor(const RefineArgs& args) {
  return args.window >= 0 ? args.window : args.kitti_root.empty() ? 30 : 0;
}

// Adds the options above to a command.
void AddRefineOptions(CLI::App* command, RefineArgs* args);
// Throws Error for an unknown term, a malformed sigma or invalid values.
geometry::RefineOptions MakeRefineOptions(const RefineArgs& args);

// The frames of the split: detections from DET_DIR/<id>.txt (+ sidecar from --sidecar-dir or
// beside it), P2 from ROOT/training/calib, sizes from the image, else --image-sizes, else
// ROOT/training/image_sizes.txt. Without a KITTI root, the frames, their sizes and the camera of
// `monolss detect`'s own-camera output (DET_DIR/image_sizes.txt, DET_DIR/camera.txt). Throws
// Error naming the id and file of the first problem.
std::vector<geometry::RefineInput> LoadRefineInputs(const RefineArgs& args);

struct RefineRun {
  std::vector<std::vector<Detection>> refined;  // per input
  std::vector<geometry::RefineSummary> summaries;  // per image, or per recording in sequence mode
  double seconds = 0;
};
// Per image (args.threads at a time), or with --sequence one problem per recording (frames with
// the same P2 share one ground plane), or per window of `window` consecutive frames of one.
RefineRun RunRefiner(const geometry::Refiner& refiner, const std::vector<geometry::RefineInput>& inputs,
                     bool sequence, int window = 0);

// One line: objects, refined, kept (and why), time per image.
std::string FormatRefineCounts(const RefineRun& run, size_t num_images);

// The geometry precision of refined files: finer than KITTI's 2 decimals, so that writing does
// not undo part of the refinement (nor coarsen 4-decimal input).
inline constexpr int kRefinedDecimals = 4;

// Writes OUT/<id>.txt and OUT/<id>.json for every input.
void WriteRefined(const std::string& out_dir, const std::vector<geometry::RefineInput>& inputs,
                  const RefineRun& run);

}  // namespace monolss::apps
