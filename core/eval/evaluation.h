// The KITTI object evaluation, with exactly the official devkit's rules (evaluate_object.cpp):
// difficulties, neighbour classes (Van for Car, Person_sitting for Pedestrian), DontCare regions
// in 2D, ignored small detections, strict "> min_overlap" matching, the 41-threshold sweep,
// the precision envelope, R40 and R11 averages, and AOS. See docs/evaluation.md.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "monolss/core/kitti_label.h"

namespace monolss::eval {

inline constexpr int kNumRecallPoints = 41;
inline constexpr int kNumDifficulties = 3;  // Easy, Moderate, Hard (cumulative)

enum class EvalMetric { kImage = 0, kBev = 1, k3D = 2 };
inline constexpr int kNumMetrics = 3;

// A class to evaluate and its minimum overlaps for the 2D, BEV and 3D metrics.
struct EvalClass {
  std::string name;                   // "Car", "Pedestrian", ...; matched case-insensitively
  std::array<double, 3> min_overlap;  // indexed by EvalMetric
};

// Named overlap sets. "official": the devkit's 0.7 / 0.5 / 0.5 (Car / Pedestrian / Cyclist) for
// every metric (Van 0.7, Person_sitting 0.5, Truck 0.7). "loose": 2D as official (Truck 0.5),
// BEV and 3D 0.5 / 0.25 / 0.25 (Van 0.5, Person_sitting 0.25, Truck 0.5).
enum class OverlapSet { kOfficial, kLoose };

// The classes the evaluator knows overlaps for: Car, Pedestrian, Cyclist (the devkit's), and
// Van, Person_sitting, Truck as optional primary classes (as in the Python evaluators).
const std::vector<std::string>& KnownEvalClasses();

// Throws Error for a class name not in KnownEvalClasses().
EvalClass MakeEvalClass(const std::string& name, OverlapSet set = OverlapSet::kOfficial);

struct EvalOptions {
  std::vector<EvalClass> classes = {MakeEvalClass("Car"), MakeEvalClass("Pedestrian"),
                                    MakeEvalClass("Cyclist")};
  int num_threads = 0;  // 0: one per hardware thread
  // The devkit computes AOS only when no detection has alpha == -10. The Python evaluators
  // (kitti-object-eval-python and those built on it) decide it themselves and then take every
  // alpha as an angle, -10 included: true follows them.
  bool aos_despite_invalid_alpha = false;

  // Empty when valid, else what is wrong.
  std::string Validate() const;
};

// One image: its ground truth (with DontCare lines) and detections (with scores).
struct EvalFrame {
  std::string id;
  std::vector<KittiObject> gt;
  std::vector<KittiObject> det;
};

struct MetricCurves {
  bool evaluated = false;  // the devkit evaluates a metric only if a detection provides it
  // precision[difficulty][i]: the envelope of precision (or orientation similarity for AOS) at
  // the i-th of the 41 score thresholds (the devkit's stats_*.txt rows).
  std::array<std::array<double, kNumRecallPoints>, kNumDifficulties> precision{};
  std::array<double, kNumDifficulties> ap_r40{};  // 100 * mean of points 1..40 (see below)
  std::array<double, kNumDifficulties> ap_r11{};  // 100 * mean of points 0, 4, ..., 40
};

enum class EvalCurve { kImage = 0, kAos = 1, kBev = 2, k3D = 3 };
inline constexpr int kNumCurves = 4;
const char* CurveName(EvalCurve curve);  // "2d", "aos", "bev", "3d"

struct ClassEvaluation {
  EvalClass spec;
  std::array<int, kNumDifficulties> num_gt{};  // valid ground truth (recall denominator)
  int num_det = 0;                             // detections of this class
  std::array<MetricCurves, kNumCurves> curves;  // indexed by EvalCurve
};

struct EvalResult {
  int num_frames = 0;
  int num_det = 0;
  bool aos_computed = false;  // false when some detection has alpha == -10 (unless aos_despite_invalid_alpha)
  std::vector<ClassEvaluation> classes;
};

// Throws Error when the options are invalid.
EvalResult Evaluate(const std::vector<EvalFrame>& frames, const EvalOptions& options = {});

// 100 * mean of points 1..40 / of points 0, 4, ..., 40 of a 41-point curve. Each point is
// taken as the devkit writes it to its stats files ("%f", 6 decimals), from which KITTI's
// published numbers are computed; averaging unrounded values moves the 4th decimal now and then.
double AsWrittenByDevkit(double value);
double AveragePrecisionR40(const std::array<double, kNumRecallPoints>& curve);
double AveragePrecisionR11(const std::array<double, kNumRecallPoints>& curve);

}  // namespace monolss::eval
