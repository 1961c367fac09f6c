// monolss.evaluate, evaluate_frames and EvalResult: the evaluation pipeline
// (apps/pipeline/evaluation.h) and the evaluator in memory.
#include <array>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "annotations.h"
#include "bindings.h"
#include "monolss/apps/pipeline/evaluation.h"
#include "monolss/core/error.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/split.h"

namespace monolss::python {
namespace py = pybind11;
using namespace pybind11::literals;

namespace {

int CurveIndex(const std::string& metric) {
  for (int c = 0; c < eval::kNumCurves; ++c) {
    if (metric == eval::CurveName(static_cast<eval::EvalCurve>(c))) return c;
  }
  if (metric == "bbox" || metric == "image") return static_cast<int>(eval::EvalCurve::kImage);
  throw Error("metric: expected '2d' (or 'bbox'), 'aos', 'bev' or '3d', got '" + metric + "'");
}

int DifficultyIndex(const py::object& difficulty) {
  if (py::isinstance<py::int_>(difficulty)) {
    const int d = difficulty.cast<int>();
    if (d >= 0 && d < 3) return d;
  } else if (py::isinstance<py::str>(difficulty)) {
    const std::string d = difficulty.cast<std::string>();
    if (d == "easy") return 0;
    if (d == "moderate") return 1;
    if (d == "hard") return 2;
  }
  throw Error("difficulty: expected 'easy', 'moderate', 'hard' or 0, 1, 2");
}

const eval::ClassEvaluation& FindClass(const eval::EvalResult& result, const std::string& name) {
  for (const eval::ClassEvaluation& c : result.classes) {
    if (c.spec.name == name) return c;
  }
  std::string known;
  for (const eval::ClassEvaluation& c : result.classes) known += (known.empty() ? "" : ", ") + c.spec.name;
  throw Error("class '" + name + "' was not evaluated (evaluated: " + known + ")");
}

// classes: names; overlaps: "official", "loose", or {class: (2d, bev, 3d)}: the evaluation
// pipeline's ClassOverlaps, which checks them.
pipeline::ClassOverlaps ClassOverlapsFrom(const std::vector<std::string>& classes, const py::object& overlaps) {
  pipeline::ClassOverlaps result;
  result.classes = classes;
  if (py::isinstance<py::str>(overlaps)) {
    result.set = overlaps.cast<std::string>();
    if (result.set != "official" && result.set != "loose") {
      throw Error("overlaps: expected 'official', 'loose' or {class: (2d, bev, 3d)}, got '" + result.set + "'");
    }
    return result;
  }
  if (!py::isinstance<py::dict>(overlaps)) throw Error("overlaps: expected 'official', 'loose' or {class: (2d, bev, 3d)}");
  for (const auto& [name, values] : overlaps.cast<py::dict>()) {
    const std::string what = "overlaps['" + std::string(py::str(name)) + "']";
    if (!py::isinstance<py::str>(name)) throw Error("overlaps: class names must be str, got " + std::string(py::repr(name)));
    const auto triple = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values);
    if (!triple || triple.ndim() != 1 || triple.shape(0) != 3) throw Error(what + ": expected (2d, bev, 3d)");
    result.per_class.emplace_back(name.cast<std::string>(), std::array<double, 3>{triple.at(0), triple.at(1), triple.at(2)});
  }
  return result;
}

eval::EvalOptions MakeEvalOptions(const std::vector<std::string>& classes, const py::object& overlaps, int threads) {
  if (threads < 0) throw Error("threads: expected 0 (one per core) or more, got " + std::to_string(threads));
  eval::EvalOptions options;
  options.classes = ClassOverlapsFrom(classes, overlaps).EvalClasses();
  options.num_threads = threads;
  if (const std::string problem = options.Validate(); !problem.empty()) throw Error(problem);
  return options;
}

// split: None (every label file), a split file, or ids.
void SetFrames(const py::object& split, pipeline::EvaluationOptions* options) {
  if (split.is_none()) return;
  if (py::isinstance<py::str>(split) || py::isinstance(split, py::module_::import("pathlib").attr("PurePath"))) {
    options->split = py::str(split);
    return;
  }
  options->ids.emplace();
  for (const py::handle id : split) {
    options->ids->push_back(py::isinstance<py::int_>(id) ? FormatFrameId(id.cast<long>()) : std::string(py::str(id)));
  }
}

py::array_t<double> CurveArray(const eval::MetricCurves& curves) {
  py::array_t<double> array({py::ssize_t{eval::kNumDifficulties}, py::ssize_t{eval::kNumRecallPoints}});
  for (int d = 0; d < eval::kNumDifficulties; ++d) {
    for (int i = 0; i < eval::kNumRecallPoints; ++i) array.mutable_at(d, i) = curves.precision[d][i];
  }
  return array;
}

// EvalResult as plain Python values (pickle's state) and back: every field, in order.
py::tuple StateOf(const eval::EvalResult& r) {
  py::list classes;
  for (const eval::ClassEvaluation& c : r.classes) {
    py::list curves;
    for (const eval::MetricCurves& m : c.curves) curves.append(py::make_tuple(m.evaluated, m.precision, m.ap_r40, m.ap_r11));
    classes.append(py::make_tuple(c.spec.name, c.spec.min_overlap, c.num_gt, c.num_det, curves));
  }
  return py::make_tuple(r.num_frames, r.num_det, r.aos_computed, classes);
}

eval::EvalResult ResultFromState(const py::tuple& state) {
  if (state.size() != 4) throw Error("EvalResult: not a pickled EvalResult");
  eval::EvalResult r;
  r.num_frames = state[0].cast<int>(), r.num_det = state[1].cast<int>(), r.aos_computed = state[2].cast<bool>();
  for (const py::handle item : state[3].cast<py::list>()) {
    const py::tuple c = item.cast<py::tuple>();
    eval::ClassEvaluation& ce = r.classes.emplace_back();
    ce.spec.name = c[0].cast<std::string>(), ce.spec.min_overlap = c[1].cast<std::array<double, 3>>();
    ce.num_gt = c[2].cast<std::array<int, eval::kNumDifficulties>>(), ce.num_det = c[3].cast<int>();
    const py::list curves = c[4].cast<py::list>();
    if (curves.size() != eval::kNumCurves) throw Error("EvalResult: not a pickled EvalResult");
    for (int k = 0; k < eval::kNumCurves; ++k) {
      const py::tuple m = curves[k].cast<py::tuple>();
      eval::MetricCurves& mc = ce.curves[k];
      mc.evaluated = m[0].cast<bool>();
      mc.precision = m[1].cast<decltype(mc.precision)>();
      mc.ap_r40 = m[2].cast<decltype(mc.ap_r40)>(), mc.ap_r11 = m[3].cast<decltype(mc.ap_r11)>();
    }
  }
  return r;
}

// <EvalResult 1885 frames, 6289 detections: Car 3D R40 23.35 / 18.36 / 15.53, ...>
std::string ReprOf(const eval::EvalResult& r) {
  std::string text = "<EvalResult " + std::to_string(r.num_frames) + " frames, " + std::to_string(r.num_det) + " detections";
  const char* separator = ": ";
  for (const eval::ClassEvaluation& c : r.classes) {
    const eval::MetricCurves& m = c.curves[static_cast<int>(eval::EvalCurve::k3D)];
    char numbers[96];
    if (m.evaluated) {
      std::snprintf(numbers, sizeof(numbers), " 3D R40 %.2f / %.2f / %.2f", m.ap_r40[0], m.ap_r40[1], m.ap_r40[2]);
    } else {
      std::snprintf(numbers, sizeof(numbers), " not evaluated (no detection)");
    }
    text += separator + c.spec.name + numbers;
    separator = ", ";
  }
  return text + ">";
}

}  // namespace

void BindEvaluation(py::module_& m) {
  py::class_<eval::EvalResult>(m, "EvalResult", "The result of a KITTI evaluation: every number of `monolss eval --json`.")
      .def_readonly("num_frames", &eval::EvalResult::num_frames)
      .def_readonly("num_detections", &eval::EvalResult::num_det)
      .def_readonly("aos_computed", &eval::EvalResult::aos_computed, "False when some detection has alpha == -10")
      .def_property_readonly("classes", [](const eval::EvalResult& r) {
            std::vector<std::string> names;
            for (const auto& c : r.classes) names.push_back(c.spec.name);
            return names;
          }, "The evaluated classes, in order")
      .def("ap", [](const eval::EvalResult& r, const std::string& cls, const std::string& metric,
                    const py::object& difficulty, int points) {
            if (points != 40 && points != 11) throw Error("points: expected 40 (R40) or 11 (R11)");
            const eval::MetricCurves& m = FindClass(r, cls).curves[CurveIndex(metric)];
            if (!m.evaluated) throw Error(cls + " " + metric + ": not evaluated (no detection provides it)");
            const int d = DifficultyIndex(difficulty);
            return points == 40 ? m.ap_r40[d] : m.ap_r11[d];
          }, "cls"_a, "metric"_a = "3d", "difficulty"_a = "moderate", "points"_a = 40,
          "Average precision in percent, as KITTI publishes it.\n\n"
          "cls: 'Car', ...; metric: '2d' (or 'bbox'), 'aos', 'bev', '3d'; difficulty: 'easy', "
          "'moderate', 'hard' (or 0, 1, 2); points: 40 (R40) or 11 (R11).")
      .def("evaluated", [](const eval::EvalResult& r, const std::string& cls, const std::string& metric) {
            return FindClass(r, cls).curves[CurveIndex(metric)].evaluated;
          }, "cls"_a, "metric"_a = "3d",
          "Whether the devkit evaluated this class and metric: it does not where no detection of the class "
          "exists, and then ap() raises.")
      .def("curve", [](const eval::EvalResult& r, const std::string& cls, const std::string& metric) {
            return CurveArray(FindClass(r, cls).curves[CurveIndex(metric)]);
          }, "cls"_a, "metric"_a = "3d",
          "The 41-point precision curves as a (3, 41) array: rows easy, moderate, hard (the devkit's stats files).")
      .def("num_gt", [](const eval::EvalResult& r, const std::string& cls) { return FindClass(r, cls).num_gt; },
           "cls"_a, "Valid ground-truth objects per difficulty (the recall denominators).")
      .def("__repr__", &ReprOf)
      .def(py::pickle(&StateOf, &ResultFromState))
      .def("table", &eval::FormatEvalTable, "The table `monolss eval` prints.")
      .def("to_json", &eval::EvalResultToJson, "The JSON document of `monolss eval --json`.")
      .def("as_dict",
           [](const eval::EvalResult& r) {
             return py::module_::import("json").attr("loads")(eval::EvalResultToJson(r)).cast<py::dict>();
           },
           "Every number of `monolss eval --json`, as Python objects.")
      .def("stats_files", [](const eval::EvalResult& r, const std::string& dir) { eval::WriteDevkitStats(r, dir); },
           "dir"_a, "Writes the devkit's stats_<class>_*.txt files into dir.");

  m.def("evaluate",
        [](const std::string& gt_dir, const std::string& det_dir, const py::object& split,
           const std::vector<std::string>& classes, const py::object& overlaps, int threads, bool missing_as_empty) {
          pipeline::EvaluationOptions options;
          options.gt_dir = gt_dir, options.det_dir = det_dir;
          SetFrames(split, &options);
          options.classes = ClassOverlapsFrom(classes, overlaps);
          options.threads = threads, options.missing_as_empty = missing_as_empty;
          py::gil_scoped_release release;
          return pipeline::RunEvaluation(options).result;
        },
        "gt_dir"_a, "det_dir"_a, "split"_a = py::none(), "classes"_a = std::vector<std::string>{"Car", "Pedestrian", "Cyclist"},
        "overlaps"_a = "official", "threads"_a = 0, "missing_as_empty"_a = false,
        "Evaluates KITTI result files exactly like the official devkit (and `monolss eval`).\n\n"
        "gt_dir: the label directory (ROOT/training/label_2).\n"
        "det_dir: one <id>.txt result file per frame (16 fields, score last).\n"
        "split: None (every label file), a split file, or a list of ids (str or int).\n"
        "classes: the classes to evaluate (Car, Pedestrian, Cyclist, Van, Person_sitting, Truck).\n"
        "overlaps: 'official' (0.7/0.5/0.5), 'loose' (BEV and 3D 0.5/0.25/0.25) or {class: (2d, bev, 3d)}.\n"
        "threads: 0 for one per core. missing_as_empty: a missing result file is a frame without detections.\n"
        "Returns an EvalResult; raises monolss.Error naming the file, line and field of bad input.");

  m.def("evaluate_frames",
        [](const py::sequence& gt, const py::sequence& dt, const std::string& dimensions,
           const std::vector<std::string>& classes, const py::object& overlaps, int threads,
           bool aos_despite_invalid_alpha) {
          if (py::len(gt) != py::len(dt)) {
            throw Error("gt and dt must hold the same number of frames (" + std::to_string(py::len(gt)) + " and " +
                        std::to_string(py::len(dt)) + ")");
          }
          eval::EvalOptions options = MakeEvalOptions(classes, overlaps, threads);
          options.aos_despite_invalid_alpha = aos_despite_invalid_alpha;
          const DimensionOrder order = ParseDimensionOrder(dimensions);
          std::vector<eval::EvalFrame> frames(py::len(gt));
          std::vector<std::vector<KittiObject>> gt_objects(frames.size()), dt_objects(frames.size());
          for (size_t i = 0; i < frames.size(); ++i) {
            gt_objects[i] = ObjectsFromAnnotation(gt[i], "gt[" + std::to_string(i) + "]", false, order);
            dt_objects[i] = ObjectsFromAnnotation(dt[i], "dt[" + std::to_string(i) + "]", true, order);
          }
          CheckDimensionOrder(gt_objects, "gt", order);
          CheckDimensionOrder(dt_objects, "dt", order);
          for (size_t i = 0; i < frames.size(); ++i) {
            frames[i].id = std::to_string(i);
            frames[i].gt = std::move(gt_objects[i]), frames[i].det = std::move(dt_objects[i]);
          }
          py::gil_scoped_release release;
          return eval::Evaluate(frames, options);
        },
        "gt"_a, "dt"_a, py::kw_only(), "dimensions"_a, "classes"_a = std::vector<std::string>{"Car", "Pedestrian", "Cyclist"},
        "overlaps"_a = "official", "threads"_a = 0, "aos_despite_invalid_alpha"_a = false,
        "Evaluates in memory (no files): what a training loop has after its validation pass.\n\n"
        "gt, dt: one dict per frame with arrays name (N,), truncated (N,), occluded (N,), alpha (N,), "
        "bbox (N,4) x1 y1 x2 y2, dimensions (N,3), location (N,3), rotation_y (N,), and score (N,) in dt. "
        "gt keeps its DontCare entries.\n"
        "dimensions (required): the column order of 'dimensions': 'hwl' (KITTI's files) or 'lhw' "
        "(kitti-object-eval-python's annotations, as kitti_common.get_label_annos makes them). Columns that "
        "cannot be in that order (most Cars not longest along l, most Pedestrians not tallest along h) raise.\n"
        "aos_despite_invalid_alpha: the devkit computes no AOS when a detection has alpha == -10; True takes "
        "every alpha as an angle, as kitti-object-eval-python does.\n"
        "The other arguments are those of evaluate().");
}

}  // namespace monolss::python
