// The devkit's evaluate_object.cpp, restructured for speed but not for results: overlaps are
// computed once per frame and metric (and only for pairs that can match), every
// (class, metric, difficulty) runs as an independent task, and within a task frames and
// thresholds are visited in the devkit's order so that every sum is bit-identical.
#include <strings.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "monolss/core/error.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/iou.h"
#include "monolss/core/parallel.h"

namespace monolss::eval {
namespace {

constexpr int kMinHeight[kNumDifficulties] = {40, 25, 25};
constexpr int kMaxOcclusion[kNumDifficulties] = {0, 1, 2};
constexpr double kMaxTruncation[kNumDifficulties] = {0.15, 0.3, 0.5};
constexpr double kNoDetection = -10000000;

bool SameName(const std::string& a, const std::string& b) {
  return strcasecmp(a.c_str(), b.c_str()) == 0;
}

// The class whose "neighbour" a ground-truth type is: it may absorb detections of that class
// but never counts as a miss.
const char* NeighbourOf(const std::string& type) {
  if (SameName(type, "Van")) return "Car";
  if (SameName(type, "Person_sitting")) return "Pedestrian";
  return nullptr;
}

// The devkit reads the detection height as int32_t(fabs(y1 - y2)).
int DetectionHeight(const Box2D& box) {
  const double h = std::fabs(box.y1 - box.y2);
  return h < 1e9 ? static_cast<int>(h) : 1000000000;
}

struct Candidate {
  int det;
  double overlap;
};

// Everything about one frame that does not depend on the class, metric or difficulty.
struct PreparedFrame {
  std::vector<int> gt_class;      // index of the evaluated class of this type, or -1
  std::vector<int> gt_neighbour;  // index of the class this type is a neighbour of, or -1
  std::vector<int> det_class;
  std::vector<int> det_height;
  // candidates[metric][gt]: detections overlapping this ground truth by more than the smallest
  // min_overlap of any class, in detection order (ties resolve to the first, as in the devkit).
  std::array<std::vector<std::vector<Candidate>>, kNumMetrics> candidates;
  // dontcare[metric][det]: the largest overlap (intersection / detection size) with a DontCare
  // region; a detection above min_overlap there is neither TP nor FP.
  std::array<std::vector<double>, kNumMetrics> dontcare;
};

double PairOverlap(EvalMetric metric, const KittiObject& det, const KittiObject& gt,
                   OverlapNormalizer normalizer) {
  switch (metric) {
    case EvalMetric::kImage:
      return Overlap2D(det.box, gt.box, normalizer);
    case EvalMetric::kBev:
      return OverlapBev(det.box3d, gt.box3d, normalizer);
    case EvalMetric::k3D:
      return Overlap3D(det.box3d, gt.box3d, normalizer);
  }
  return 0;
}

PreparedFrame PrepareFrame(const EvalFrame& frame, const EvalOptions& options,
                           const std::array<bool, kNumMetrics>& metric_needed) {
  PreparedFrame p;
  const auto class_index = [&](const std::string& type) {
    for (size_t c = 0; c < options.classes.size(); ++c) {
      if (SameName(type, options.classes[c].name)) return static_cast<int>(c);
    }
    return -1;
  };
  for (const KittiObject& g : frame.gt) {
    p.gt_class.push_back(class_index(g.type));
    const char* neighbour_of = NeighbourOf(g.type);
    p.gt_neighbour.push_back(neighbour_of ? class_index(neighbour_of) : -1);
  }
  for (const KittiObject& d : frame.det) {
    p.det_class.push_back(class_index(d.type));
    p.det_height.push_back(DetectionHeight(d.box));
  }

  for (int m = 0; m < kNumMetrics; ++m) {
    if (!metric_needed[m]) continue;
    const auto metric = static_cast<EvalMetric>(m);
    double smallest_min_overlap = std::numeric_limits<double>::infinity();
    for (const EvalClass& c : options.classes) {
      smallest_min_overlap = std::min(smallest_min_overlap, c.min_overlap[m]);
    }
    p.candidates[m].resize(frame.gt.size());
    p.dontcare[m].assign(frame.det.size(), -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < frame.gt.size(); ++i) {
      const bool is_dontcare = SameName(frame.gt[i].type, "DontCare");
      const bool relevant = p.gt_class[i] >= 0 || p.gt_neighbour[i] >= 0;
      if (!is_dontcare && !relevant) continue;
      for (size_t j = 0; j < frame.det.size(); ++j) {
        // Only detections of an evaluated class or small enough to be "ignored" can match.
        if (p.det_class[j] < 0 && p.det_height[j] >= kMinHeight[0]) continue;
        if (relevant) {
          const double o =
              PairOverlap(metric, frame.det[j], frame.gt[i], OverlapNormalizer::kUnion);
          if (o > smallest_min_overlap) {
            p.candidates[m][i].push_back({static_cast<int>(j), o});
          }
        }
        if (is_dontcare && p.det_class[j] >= 0) {
          const double o =
              PairOverlap(metric, frame.det[j], frame.gt[i], OverlapNormalizer::kFirst);
          if (o > p.dontcare[m][j]) p.dontcare[m][j] = o;
        }
      }
    }
  }
  return p;
}

struct FrameStats {
  int tp = 0, fp = 0, fn = 0;
  double similarity = 0;  // -1 when the frame had neither TP nor FP
};

// One (class, metric, difficulty) evaluation: the devkit's eval_class.
class ClassMetricTask {
 public:
  ClassMetricTask(const std::vector<EvalFrame>& frames, const std::vector<PreparedFrame>& prepared,
                  int class_index, double min_overlap, EvalMetric metric, int difficulty,
                  bool compute_aos)
      : frames_(frames),
        prepared_(prepared),
        class_(class_index),
        min_overlap_(min_overlap),
        metric_(static_cast<int>(metric)),
        difficulty_(difficulty),
        compute_aos_(compute_aos) {}

  // Fills precision (and aos when computed); returns the number of valid ground truth.
  int Run(std::array<double, kNumRecallPoints>* precision,
          std::array<double, kNumRecallPoints>* aos) {
    int n_gt = 0;
    std::vector<double> scores;
    for (size_t f = 0; f < frames_.size(); ++f) {
      Classify(f, &n_gt);
      Match(f, /*compute_fp=*/false, 0.0, &scores);
    }
    const std::vector<double> thresholds = Thresholds(&scores, n_gt);

    std::vector<FrameStats> totals(thresholds.size());
    for (size_t f = 0; f < frames_.size(); ++f) {
      Classify(f, nullptr);
      for (size_t t = 0; t < thresholds.size(); ++t) {
        const FrameStats s = Match(f, /*compute_fp=*/true, thresholds[t], nullptr);
        totals[t].tp += s.tp;
        totals[t].fp += s.fp;
        totals[t].fn += s.fn;
        if (s.similarity != -1) totals[t].similarity += s.similarity;
      }
    }

    precision->fill(0);
    aos->fill(0);
    const size_t n = std::min<size_t>(thresholds.size(), kNumRecallPoints);
    for (size_t i = 0; i < n; ++i) {
      (*precision)[i] = totals[i].tp / static_cast<double>(totals[i].tp + totals[i].fp);
      if (compute_aos_) {
        (*aos)[i] = totals[i].similarity / static_cast<double>(totals[i].tp + totals[i].fp);
      }
    }
    for (size_t i = 0; i < n; ++i) {
      (*precision)[i] = *std::max_element(precision->begin() + i, precision->end());
      if (compute_aos_) (*aos)[i] = *std::max_element(aos->begin() + i, aos->end());
    }
    return n_gt;
  }

 private:
  // The devkit's cleanData: ignored_gt in {0 valid, 1 ignored, -1 other}, ignored_det in
  // {0 same class, 1 too small (any class), -1 other}.
  void Classify(size_t f, int* n_gt) {
    const EvalFrame& frame = frames_[f];
    const PreparedFrame& p = prepared_[f];
    ignored_gt_.resize(frame.gt.size());
    for (size_t i = 0; i < frame.gt.size(); ++i) {
      const KittiObject& g = frame.gt[i];
      const int valid_class = p.gt_class[i] == class_ ? 1 : (p.gt_neighbour[i] == class_ ? 0 : -1);
      const double height = g.box.y2 - g.box.y1;
      const bool ignore = g.occluded > kMaxOcclusion[difficulty_] ||
                          g.truncated > kMaxTruncation[difficulty_] ||
                          height <= kMinHeight[difficulty_];
      if (valid_class == 1 && !ignore) {
        ignored_gt_[i] = 0;
        if (n_gt) ++*n_gt;
      } else if (valid_class == 0 || (ignore && valid_class == 1)) {
        ignored_gt_[i] = 1;
      } else {
        ignored_gt_[i] = -1;
      }
    }
    ignored_det_.resize(frame.det.size());
    for (size_t j = 0; j < frame.det.size(); ++j) {
      if (p.det_height[j] < kMinHeight[difficulty_]) {
        ignored_det_[j] = 1;
      } else {
        ignored_det_[j] = p.det_class[j] == class_ ? 0 : -1;
      }
    }
  }

  // The devkit's computeStatistics. Pass 1 (compute_fp false) pushes TP scores to `scores`.
  FrameStats Match(size_t f, bool compute_fp, double threshold, std::vector<double>* scores) {
    const EvalFrame& frame = frames_[f];
    const PreparedFrame& p = prepared_[f];
    const std::vector<std::vector<Candidate>>& candidates = p.candidates[metric_];
    FrameStats stats;
    assigned_.assign(frame.det.size(), 0);
    double similarity = 0;
    const auto below_threshold = [&](int j) {
      return compute_fp && frame.det[j].score.value_or(0) < threshold;
    };

    for (size_t i = 0; i < frame.gt.size(); ++i) {
      if (ignored_gt_[i] == -1) continue;
      int det_idx = -1;
      double valid_detection = kNoDetection;
      double max_overlap = 0;
      bool assigned_ignored_det = false;
      for (const Candidate& c : candidates[i]) {
        const int j = c.det;
        if (ignored_det_[j] == -1 || assigned_[j] || below_threshold(j)) continue;
        if (!(c.overlap > min_overlap_)) continue;
        const double score = frame.det[j].score.value_or(0);
        if (!compute_fp) {
          if (score > valid_detection) {
            det_idx = j;
            valid_detection = score;
          }
        } else if ((c.overlap > max_overlap || assigned_ignored_det) && ignored_det_[j] == 0) {
          max_overlap = c.overlap;
          det_idx = j;
          valid_detection = 1;
          assigned_ignored_det = false;
        } else if (valid_detection == kNoDetection && ignored_det_[j] == 1) {
          det_idx = j;
          valid_detection = 1;
          assigned_ignored_det = true;
        }
      }

      if (valid_detection == kNoDetection && ignored_gt_[i] == 0) {
        ++stats.fn;
      } else if (valid_detection != kNoDetection &&
                 (ignored_gt_[i] == 1 || ignored_det_[det_idx] == 1)) {
        assigned_[det_idx] = 1;
      } else if (valid_detection != kNoDetection) {
        ++stats.tp;
        if (scores) scores->push_back(frame.det[det_idx].score.value_or(0));
        if (compute_aos_ && compute_fp) {
          const double delta = frame.gt[i].alpha - frame.det[det_idx].alpha;
          similarity += (1.0 + std::cos(delta)) / 2.0;
        }
        assigned_[det_idx] = 1;
      }
    }

    if (compute_fp) {
      const std::vector<double>& dontcare = p.dontcare[metric_];
      for (size_t j = 0; j < frame.det.size(); ++j) {
        if (assigned_[j] || ignored_det_[j] != 0 || below_threshold(static_cast<int>(j))) continue;
        // Detections inside a DontCare region are neither TP nor FP.
        if (!(dontcare[j] > min_overlap_)) ++stats.fp;
      }
      if (compute_aos_) stats.similarity = (stats.tp > 0 || stats.fp > 0) ? similarity : -1;
    }
    return stats;
  }

  // The devkit's getThresholds: scores at (approximately) linearly spaced recall.
  static std::vector<double> Thresholds(std::vector<double>* scores, int n_gt) {
    std::vector<double>& v = *scores;
    std::sort(v.begin(), v.end(), std::greater<double>());
    std::vector<double> t;
    double current_recall = 0;
    for (size_t i = 0; i < v.size(); ++i) {
      const double l_recall = static_cast<double>(i + 1) / n_gt;
      const bool last = i + 1 == v.size();
      const double r_recall = last ? l_recall : static_cast<double>(i + 2) / n_gt;
      if ((r_recall - current_recall) < (current_recall - l_recall) && !last) continue;
      t.push_back(v[i]);
      current_recall += 1.0 / (kNumRecallPoints - 1.0);
    }
    return t;
  }

  const std::vector<EvalFrame>& frames_;
  const std::vector<PreparedFrame>& prepared_;
  const int class_;
  const double min_overlap_;
  const int metric_;
  const int difficulty_;
  const bool compute_aos_;
  std::vector<int> ignored_gt_, ignored_det_;
  std::vector<char> assigned_;
};

}  // namespace

const std::vector<std::string>& KnownEvalClasses() {
  static const std::vector<std::string> kClasses = {"Car", "Pedestrian",     "Cyclist",
                                                    "Van", "Person_sitting", "Truck"};
  return kClasses;
}

EvalClass MakeEvalClass(const std::string& name, OverlapSet set) {
  // Rows: official 2D/BEV/3D (identical), loose 2D, loose BEV/3D.
  static const double kOfficial[6] = {0.7, 0.5, 0.5, 0.7, 0.5, 0.7};
  static const double kLoose2D[6] = {0.7, 0.5, 0.5, 0.7, 0.5, 0.5};
  static const double kLoose3D[6] = {0.5, 0.25, 0.25, 0.5, 0.25, 0.5};
  const std::vector<std::string>& known = KnownEvalClasses();
  for (size_t c = 0; c < known.size(); ++c) {
    if (!SameName(name, known[c])) continue;
    if (set == OverlapSet::kOfficial) return {known[c], {kOfficial[c], kOfficial[c], kOfficial[c]}};
    return {known[c], {kLoose2D[c], kLoose3D[c], kLoose3D[c]}};
  }
  std::string list;
  for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
  throw Error("unknown evaluation class '" + name + "' (known: " + list + ")");
}

std::string EvalOptions::Validate() const {
  if (classes.empty()) return "no classes to evaluate";
  for (size_t c = 0; c < classes.size(); ++c) {
    if (classes[c].name.empty() || SameName(classes[c].name, "DontCare")) {
      return "invalid class name '" + classes[c].name + "'";
    }
    for (size_t k = 0; k < c; ++k) {
      if (SameName(classes[k].name, classes[c].name)) {
        return "class '" + classes[c].name + "' given twice";
      }
    }
    for (double o : classes[c].min_overlap) {
      if (!(o >= 0 && o < 1)) {
        return "min overlap of " + classes[c].name + " must be in [0, 1), got " +
               std::to_string(o);
      }
    }
  }
  return "";
}

const char* CurveName(EvalCurve curve) {
  static const char* kNames[kNumCurves] = {"2d", "aos", "bev", "3d"};
  return kNames[static_cast<int>(curve)];
}

double AsWrittenByDevkit(double value) {
  char text[64];
  std::snprintf(text, sizeof(text), "%f", value);
  return std::strtod(text, nullptr);
}

double AveragePrecisionR40(const std::array<double, kNumRecallPoints>& curve) {
  double sum = 0;
  for (int i = 1; i < kNumRecallPoints; ++i) sum += AsWrittenByDevkit(curve[i]);
  return sum / 40 * 100;
}

double AveragePrecisionR11(const std::array<double, kNumRecallPoints>& curve) {
  double sum = 0;
  for (int i = 0; i < kNumRecallPoints; i += 4) sum += AsWrittenByDevkit(curve[i]);
  return sum / 11 * 100;
}

EvalResult Evaluate(const std::vector<EvalFrame>& frames, const EvalOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty()) {
    throw Error("evaluation options: " + problem);
  }
  const int num_classes = static_cast<int>(options.classes.size());
  EvalResult result;
  result.num_frames = static_cast<int>(frames.size());
  result.classes.resize(num_classes);

  // Which class and metric the detections allow (the devkit's eval_image/ground/3d flags), and
  // whether AOS is computed (no detection with alpha == -10).
  std::vector<std::array<bool, kNumMetrics>> evaluated(num_classes, {false, false, false});
  result.aos_computed = true;
  for (const EvalFrame& frame : frames) {
    for (const KittiObject& d : frame.det) {
      ++result.num_det;
      if (d.alpha == -10 && !options.aos_despite_invalid_alpha) result.aos_computed = false;
      for (int c = 0; c < num_classes; ++c) {
        if (!SameName(d.type, options.classes[c].name)) continue;
        ++result.classes[c].num_det;
        const Box3D& b = d.box3d;
        if (d.box.x1 >= 0) evaluated[c][0] = true;
        if (b.x != -1000 && b.z != -1000 && b.w > 0 && b.l > 0) evaluated[c][1] = true;
        if (b.x != -1000 && b.y != -1000 && b.z != -1000 && b.h > 0 && b.w > 0 && b.l > 0) {
          evaluated[c][2] = true;
        }
        break;
      }
    }
  }
  std::array<bool, kNumMetrics> metric_needed = {false, false, false};
  for (int c = 0; c < num_classes; ++c)
    for (int m = 0; m < kNumMetrics; ++m) metric_needed[m] = metric_needed[m] || evaluated[c][m];

  std::vector<PreparedFrame> prepared(frames.size());
  ParallelFor(static_cast<int>(frames.size()), options.num_threads, [&](int f) {
    prepared[f] = PrepareFrame(frames[f], options, metric_needed);
  });

  struct Task {
    int c, m, d;
  };
  std::vector<Task> tasks;
  for (int c = 0; c < num_classes; ++c)
    for (int m = 0; m < kNumMetrics; ++m)
      for (int d = 0; d < kNumDifficulties; ++d)
        if (evaluated[c][m]) tasks.push_back({c, m, d});

  // Every metric of a class counts the same valid ground truth; the first evaluated one reports.
  std::vector<int> first_metric(num_classes, -1);
  for (int c = 0; c < num_classes; ++c) {
    result.classes[c].spec = options.classes[c];
    for (int m = kNumMetrics - 1; m >= 0; --m)
      if (evaluated[c][m]) first_metric[c] = m;
  }
  ParallelFor(static_cast<int>(tasks.size()), options.num_threads, [&](int k) {
    const Task& task = tasks[k];
    ClassEvaluation& ce = result.classes[task.c];
    const bool aos = task.m == 0 && result.aos_computed;
    const EvalCurve curve = task.m == 0 ? EvalCurve::kImage
                            : task.m == 1 ? EvalCurve::kBev
                                          : EvalCurve::k3D;
    std::array<double, kNumRecallPoints> aos_curve{};
    ClassMetricTask runner(frames, prepared, task.c, options.classes[task.c].min_overlap[task.m],
                           static_cast<EvalMetric>(task.m), task.d, aos);
    const int n_gt =
        runner.Run(&ce.curves[static_cast<int>(curve)].precision[task.d], &aos_curve);
    if (task.m == first_metric[task.c]) ce.num_gt[task.d] = n_gt;
    if (aos) ce.curves[static_cast<int>(EvalCurve::kAos)].precision[task.d] = aos_curve;
  });

  for (int c = 0; c < num_classes; ++c) {
    ClassEvaluation& ce = result.classes[c];
    ce.curves[static_cast<int>(EvalCurve::kImage)].evaluated = evaluated[c][0];
    ce.curves[static_cast<int>(EvalCurve::kAos)].evaluated = evaluated[c][0] && result.aos_computed;
    ce.curves[static_cast<int>(EvalCurve::kBev)].evaluated = evaluated[c][1];
    ce.curves[static_cast<int>(EvalCurve::k3D)].evaluated = evaluated[c][2];
    for (MetricCurves& curve : ce.curves) {
      if (!curve.evaluated) continue;
      for (int d = 0; d < kNumDifficulties; ++d) {
        curve.ap_r40[d] = AveragePrecisionR40(curve.precision[d]);
        curve.ap_r11[d] = AveragePrecisionR11(curve.precision[d]);
      }
    }
  }
  return result;
}

}  // namespace monolss::eval
