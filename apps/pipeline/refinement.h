// The refinement pipeline under `monolss refine`, `monolss refine-eval` and Python's Refiner:
// which frames (a KITTI split, or `monolss detect`'s output for one's own images or video),
// how they are grouped into problems (per image, per recording, per window), the Ceres run, the
// refined files as one output set, and the report line. Every default is decided here.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "monolss/core/run_paths.h"
#include "monolss/geometry/refiner.h"

namespace monolss::pipeline {

// How to refine: the terms, the solver and the grouping of frames into problems.
struct RefineSettings {
  std::vector<std::string> enable, disable;            // term names; disable applies after enable
  std::vector<std::pair<std::string, double>> sigmas;  // (term, sigma), each term at most once
  std::string loss = "cauchy";                         // huber, cauchy or none
  double loss_scale = 1;                               // in sigmas
  int max_iterations = 0;                              // 0: 100 per image, 1000 with sequence
  int threads = 1;                                     // frames (or problems) at a time; 0: one per core
  bool use_depth_samples = true;                       // the sidecars' 49 samples
  double depth_sigma_scale = 1;                        // for detections without a sigma of their own
  bool sequence = false;  // one problem per recording (the frames with one P2): one ground plane
  // With sequence: frames per ground plane. 0: the whole recording. -1: 30 (3 s at 10 Hz,
  // docs/cameras.md) for one's own frames, 0 for a KITTI root, whose recordings are days.
  int window = -1;

  // The refiner's options. Throws Error naming the setting that is wrong.
  geometry::RefineOptions RefinerOptions() const;
  // The window the frames get: `window`, or its default for a KITTI root or one's own frames.
  int WindowFor(bool kitti_root) const;
};

// Which frames: a KITTI split with DET_DIR/<id>.txt, or without a root what `monolss detect`
// wrote for one's own images or video (DET_DIR/camera.txt and DET_DIR/image_sizes.txt).
struct RefineFiles {
  std::string kitti_root, split;
  std::string det_dir;      // <id>.txt in KITTI's result format
  std::string sidecar_dir;  // <id>.json; default: beside the .txt files
  std::string image_sizes;  // for frames without images; default ROOT/training/image_sizes.txt
                            // or DET_DIR/image_sizes.txt

  // The files and directories read (outputs must stay apart from them).
  void Declare(RunPaths* paths) const;
};

// The frames, each with its detections (and sidecars), P2 and image size. Reads `threads`
// frames at a time; throws Error naming the id and file of the first problem.
std::vector<geometry::RefineInput> LoadRefineInputs(const RefineFiles& files, int threads);

struct RefineRun {
  std::vector<std::vector<Detection>> refined;     // per input
  std::vector<geometry::RefineSummary> summaries;  // per problem: image, recording or window
  double seconds = 0;
  // "N images, M objects: R refined, kept as given: ...; T ms per image".
  std::string BriefReport() const;
};

// Per image, or with settings.sequence per recording (the frames with one P2) or per window of
// consecutive frames of one (settings.WindowFor(kitti_root)).
RefineRun RefineFrames(const geometry::Refiner& refiner, const std::vector<geometry::RefineInput>& inputs,
                       const RefineSettings& settings, bool kitti_root);

// The geometry precision of refined files: finer than KITTI's 2 decimals, so that writing does
// not undo part of the refinement (nor coarsen 4-decimal input).
inline constexpr int kRefinedDecimals = 4;

// Writes DIR/<id>.txt and DIR/<id>.json for every input.
void WriteRefined(const std::string& dir, const std::vector<geometry::RefineInput>& inputs, const RefineRun& run);

// A whole refinement: the files, refined, written to `out_dir` as one output set (none when
// empty), which replaces an earlier set of the same kind as a whole.
struct RefinementOptions {
  RefineFiles files;
  RefineSettings settings;
  std::string out_dir;
  bool overwrite = false;  // also into a directory holding files this pipeline did not write

  // Throws Error for options that do not go together or are out of range.
  void Validate() const;
};

struct Refinement {
  std::vector<geometry::RefineInput> inputs;
  RefineRun run;
};

// Validates, checks that outputs do not meet inputs, loads, refines and writes. Throws Error.
Refinement RunRefinement(const RefinementOptions& options);

}  // namespace monolss::pipeline
