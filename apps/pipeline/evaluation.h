// The evaluation pipeline under `monolss eval` and Python's monolss.evaluate: the frames (a
// KITTI split, a label directory, or ids), the classes at their minimum overlaps, the devkit's
// evaluation, and the outputs (JSON, the devkit's stats files, precision/recall plots).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "monolss/core/eval/eval_input.h"
#include "monolss/core/eval/evaluation.h"

namespace monolss::pipeline {

// The classes to evaluate and their minimum overlaps (2D, BEV, 3D): a named set, then
// optionally the same three for every class, then some classes' own.
struct ClassOverlaps {
  std::vector<std::string> classes = {"Car", "Pedestrian", "Cyclist"};
  std::string set = "official";  // official (0.7/0.5/0.5) or loose (BEV and 3D 0.5/0.25/0.25)
  std::optional<std::array<double, 3>> all;
  std::vector<std::pair<std::string, std::array<double, 3>>> per_class;  // class names as in `classes`

  // Throws Error for an unknown set or class, a class given twice, or one not among `classes`.
  std::vector<eval::EvalClass> EvalClasses() const;
};

struct EvaluationOptions {
  // The ground truth: a label directory, or ROOT/training/label_2 of a KITTI root (one of them).
  std::string gt_dir, kitti_root;
  std::string det_dir;  // <id>.txt result files
  // The frames: ids, else the split (a file, or a name in ROOT/ImageSets), else every label file.
  std::optional<std::vector<std::string>> ids;
  std::string split;
  ClassOverlaps classes;
  int threads = 0;  // 0: one per core
  bool missing_as_empty = false, lenient = false;
  // Outputs, each optional: the JSON (replaced atomically), stats and plots (output sets).
  std::string json_path, stats_dir, plots_dir;
  bool overwrite = false;  // also into directories holding files this pipeline did not write

  // Throws Error for options that do not go together or are out of range.
  void Validate() const;
};

struct Evaluation {
  eval::EvalResult result;
  eval::EvalInputStats input;  // skipped lines and missing files (with lenient, missing_as_empty)
};

// Validates, checks that outputs do not meet inputs, loads, evaluates and writes. Throws Error.
Evaluation RunEvaluation(const EvaluationOptions& options);

}  // namespace monolss::pipeline
