// The `monolss` Python module's native part (_monolss): evaluation, refinement, detection and
// synthetic data over the C++ libraries. Long calls release the GIL; monolss::Error becomes
// monolss.Error (a ValueError) with the same file/line/field message, and so do file system
// refusals (permission, full disk), with the path.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "annotations.h"
#include "apps/refine_inputs.h"
#include "monolss/core/calibration.h"
#include "monolss/core/camera.h"
#include "monolss/core/image_io.h"
#include "monolss/core/error.h"
#include "monolss/core/eval/eval_input.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_set.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/split.h"
#include "monolss/core/synth/synth_dataset.h"
#include "monolss/core/synth/synth_predictions.h"
#include "monolss/geometry/refiner.h"
#include "monolss/nn/detect/detector.h"

#include <opencv2/imgproc.hpp>

namespace monolss::python {
namespace py = pybind11;
using namespace pybind11::literals;

namespace {

// ---- evaluation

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

// classes: names; overlaps: "official", "loose", or {class: (2d, bev, 3d)}.
eval::EvalOptions MakeEvalOptions(const std::vector<std::string>& classes, const py::object& overlaps, int threads) {
  eval::OverlapSet set = eval::OverlapSet::kOfficial;
  std::map<std::string, std::array<double, 3>> custom;
  if (py::isinstance<py::str>(overlaps)) {
    const std::string name = overlaps.cast<std::string>();
    if (name == "loose") set = eval::OverlapSet::kLoose;
    else if (name != "official") throw Error("overlaps: expected 'official', 'loose' or {class: (2d, bev, 3d)}, got '" + name + "'");
  } else {
    custom = overlaps.cast<std::map<std::string, std::array<double, 3>>>();
  }
  eval::EvalOptions options;
  options.classes.clear();
  for (const std::string& name : classes) options.classes.push_back(eval::MakeEvalClass(name, set));
  for (const auto& [name, values] : custom) {
    bool found = false;
    for (eval::EvalClass& c : options.classes) {
      if (c.name == name) c.min_overlap = values, found = true;
    }
    if (!found) throw Error("overlaps: class '" + name + "' is not among the classes");
  }
  options.num_threads = threads;
  if (const std::string problem = options.Validate(); !problem.empty()) throw Error(problem);
  return options;
}

std::vector<std::string> SplitIds(const std::string& gt_dir, const py::object& split) {
  if (split.is_none()) return ListLabelIds(gt_dir);
  if (py::isinstance<py::str>(split) || py::isinstance(split, py::module_::import("pathlib").attr("PurePath"))) {
    return ReadSplitFile(py::str(split));
  }
  std::vector<std::string> ids;
  for (const py::handle id : split) {
    ids.push_back(py::isinstance<py::int_>(id) ? FormatFrameId(id.cast<long>()) : std::string(py::str(id)));
  }
  return ids;
}

py::array_t<double> CurveArray(const eval::MetricCurves& curves) {
  py::array_t<double> array({py::ssize_t{eval::kNumDifficulties}, py::ssize_t{eval::kNumRecallPoints}});
  for (int d = 0; d < eval::kNumDifficulties; ++d) {
    for (int i = 0; i < eval::kNumRecallPoints; ++i) array.mutable_at(d, i) = curves.precision[d][i];
  }
  return array;
}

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
      .def("curve", [](const eval::EvalResult& r, const std::string& cls, const std::string& metric) {
            return CurveArray(FindClass(r, cls).curves[CurveIndex(metric)]);
          }, "cls"_a, "metric"_a = "3d",
          "The 41-point precision curves as a (3, 41) array: rows easy, moderate, hard (the devkit's stats files).")
      .def("num_gt", [](const eval::EvalResult& r, const std::string& cls) { return FindClass(r, cls).num_gt; },
           "cls"_a, "Valid ground-truth objects per difficulty (the recall denominators).")
      .def("table", &eval::FormatEvalTable, "The table `monolss eval` prints.")
      .def("to_json", &eval::EvalResultToJson, "The JSON document of `monolss eval --json`.")
      .def("stats_files", [](const eval::EvalResult& r, const std::string& dir) { eval::WriteDevkitStats(r, dir); },
           "dir"_a, "Writes the devkit's stats_<class>_*.txt files into dir.");

  m.def("evaluate",
        [](const std::string& gt_dir, const std::string& det_dir, const py::object& split,
           const std::vector<std::string>& classes, const py::object& overlaps, int threads, bool missing_as_empty) {
          const eval::EvalOptions options = MakeEvalOptions(classes, overlaps, threads);
          const std::vector<std::string> ids = SplitIds(gt_dir, split);
          py::gil_scoped_release release;
          eval::EvalInputOptions input;
          input.missing_as_empty = missing_as_empty;
          input.num_threads = threads;
          return eval::Evaluate(eval::LoadEvalFrames(gt_dir, det_dir, ids, input), options);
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
        [](const py::sequence& gt, const py::sequence& dt, const std::vector<std::string>& classes,
           const py::object& overlaps, int threads, const std::string& dimensions) {
          if (py::len(gt) != py::len(dt)) {
            throw Error("gt and dt must hold the same number of frames (" + std::to_string(py::len(gt)) + " and " +
                        std::to_string(py::len(dt)) + ")");
          }
          const eval::EvalOptions options = MakeEvalOptions(classes, overlaps, threads);
          const DimensionOrder order = ParseDimensionOrder(dimensions);
          std::vector<eval::EvalFrame> frames(py::len(gt));
          for (size_t i = 0; i < frames.size(); ++i) {
            frames[i].id = std::to_string(i);
            frames[i].gt = ObjectsFromAnnotation(gt[i], "gt[" + std::to_string(i) + "]", false, order);
            frames[i].det = ObjectsFromAnnotation(dt[i], "dt[" + std::to_string(i) + "]", true, order);
          }
          py::gil_scoped_release release;
          return eval::Evaluate(frames, options);
        },
        "gt"_a, "dt"_a, "classes"_a = std::vector<std::string>{"Car", "Pedestrian", "Cyclist"}, "overlaps"_a = "official",
        "threads"_a = 0, "dimensions"_a = "hwl",
        "Evaluates in memory (no files): what a training loop has after its validation pass.\n\n"
        "gt, dt: one dict per frame with arrays name (N,), truncated (N,), occluded (N,), alpha (N,), "
        "bbox (N,4) x1 y1 x2 y2, dimensions (N,3), location (N,3), rotation_y (N,), and score (N,) in dt. "
        "gt keeps its DontCare entries.\n"
        "dimensions: the column order of 'dimensions': 'hwl' (KITTI files) or 'lhw' (kitti-object-eval-python).\n"
        "The other arguments are those of evaluate().");
}

// A camera given as a KITTI calibration file or a (3, 4) P2, with the file's checks (finite, a
// plausible camera in KITTI's form).
Calibration CameraFrom(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::str>(value)) return ReadCalibrationFile(value.cast<std::string>());
  const auto P2 = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!P2 || P2.ndim() != 2 || P2.shape(0) != 3 || P2.shape(1) != 4) {
    throw Error(what + ": expected a (3, 4) array or a KITTI calibration file");
  }
  std::string text = "P2:";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) text += " " + py::repr(py::float_(P2.at(r, c))).cast<std::string>();
  return ParseCalibration(text + "\n", what);
}

// ---- refinement

geometry::RefineOptions RefineOptionsFrom(const py::kwargs& kwargs, apps::RefineArgs* args) {
  std::map<std::string, double> sigmas;  // set on the options directly: no round trip through text
  for (const auto& [key, value] : kwargs) {
    const std::string k = py::str(key);
    if (k == "enable") args->enable = value.cast<std::vector<std::string>>();
    else if (k == "disable") args->disable = value.cast<std::vector<std::string>>();
    else if (k == "sigmas") sigmas = value.cast<std::map<std::string, double>>();
    else if (k == "loss") args->loss = value.cast<std::string>();
    else if (k == "loss_scale") args->loss_scale = value.cast<double>();
    else if (k == "max_iterations") args->max_iterations = value.cast<int>();
    else if (k == "threads") args->threads = value.cast<int>();
    else if (k == "use_depth_samples") args->no_depth_samples = !value.cast<bool>();
    else if (k == "depth_sigma_scale") args->depth_sigma_scale = value.cast<double>();
    else if (k == "sequence") args->sequence = value.cast<bool>();
    else {
      throw Error("Refiner: unknown option '" + k + "' (enable, disable, sigmas, loss, loss_scale, max_iterations, "
                  "threads, use_depth_samples, depth_sigma_scale, sequence)");
    }
  }
  geometry::RefineOptions options = apps::MakeRefineOptions(*args);
  for (const auto& [term, sigma] : sigmas) options.term(geometry::ParseRefineTerm(term)).sigma = sigma;
  if (const std::string problem = options.Validate(); !problem.empty()) throw Error(problem);
  return options;
}

struct PyRefiner {
  apps::RefineArgs args;
  std::optional<geometry::Refiner> refiner;
};

py::dict SummaryDict(const apps::RefineRun& run, size_t num_images) {
  std::vector<int> outcome, frame;
  std::vector<double> cost_before, cost_after, depth_change;
  for (size_t s = 0; s < run.summaries.size(); ++s) {
    for (const geometry::ObjectSummary& o : run.summaries[s].objects) {
      outcome.push_back(static_cast<int>(o.outcome));
      cost_before.push_back(o.initial_cost), cost_after.push_back(o.final_cost);
      depth_change.push_back(o.depth_change);
      frame.push_back(static_cast<int>(s));
    }
  }
  py::dict d;
  d["text"] = apps::FormatRefineCounts(run, num_images);
  d["outcome"] = py::array(py::cast(outcome));
  d["cost_before"] = py::array(py::cast(cost_before));
  d["cost_after"] = py::array(py::cast(cost_after));
  d["depth_change"] = py::array(py::cast(depth_change));
  d["problem"] = py::array(py::cast(frame));
  d["seconds"] = run.seconds;
  return d;
}

void BindRefinement(py::module_& m) {
  py::class_<PyRefiner>(m, "Refiner",
                        "The Ceres refiner of `monolss refine` (docs/refinement.md).\n\n"
                        "Refiner(enable=[...], disable=[...], sigmas={'ground': 0.3}, loss='cauchy', loss_scale=1, "
                        "max_iterations=100, threads=1, use_depth_samples=True, depth_sigma_scale=1, sequence=False)")
      .def(py::init([](const py::kwargs& kwargs) {
        auto r = std::make_unique<PyRefiner>();
        r->refiner.emplace(RefineOptionsFrom(kwargs, &r->args));
        return r;
      }))
      .def("refine",
           [](const PyRefiner& self, const py::sequence& frames, const std::string& dimensions) {
             const DimensionOrder order = ParseDimensionOrder(dimensions);
             std::vector<geometry::RefineInput> inputs(py::len(frames));
             for (size_t i = 0; i < inputs.size(); ++i) {
               const std::string what = "frames[" + std::to_string(i) + "]";
               const py::dict f = frames[i].cast<py::dict>();
               for (const char* key : {"P2", "width", "height", "detections"}) {
                 if (!f.contains(key)) throw Error(what + ": missing field '" + key + "'");
               }
               inputs[i].id = f.contains("id") ? std::string(py::str(f["id"])) : std::to_string(i);
               inputs[i].P2 = CameraFrom(f["P2"], what + "['P2']").P2();
               inputs[i].width = f["width"].cast<int>(), inputs[i].height = f["height"].cast<int>();
               if (inputs[i].width <= 0 || inputs[i].height <= 0) throw Error(what + ": width and height must be positive");
               inputs[i].detections = DetectionsFromAnnotation(f["detections"], what + "['detections']", order);
             }
             apps::RefineRun run;
             {
               py::gil_scoped_release release;
               run = apps::RunRefiner(*self.refiner, inputs, self.args.sequence);
             }
             py::list refined;
             for (const auto& detections : run.refined) refined.append(AnnotationFromDetections(detections, order));
             return py::make_tuple(refined, SummaryDict(run, inputs.size()));
           },
           "frames"_a, "dimensions"_a = "hwl",
           "Refines frames in memory. frames: dicts with P2 (3,4), width, height, id (optional) and detections "
           "(an annotation dict as evaluate_frames takes, with optional depth_sigma (N,) and samples_depth, "
           "samples_sigma, samples_selection (N,49)). Returns (refined annotations, summary).")
      .def("refine_dir",
           [](const PyRefiner& self, const std::string& kitti_root, const std::string& split, const std::string& det_dir,
              const std::optional<std::string>& out_dir, const std::optional<std::string>& sidecar_dir, bool overwrite) {
             apps::RefineArgs args = self.args;
             args.kitti_root = kitti_root, args.split = split, args.det_dir = det_dir;
             args.sidecar_dir = sidecar_dir.value_or("");
             RunPaths paths;
             apps::DeclareRefineInputs(args, &paths);
             paths.OutputDir("out_dir", out_dir.value_or("")).Check();
             std::optional<OutputSet> out;
             if (out_dir) out.emplace("out_dir", *out_dir, "refine", overwrite);
             std::vector<geometry::RefineInput> inputs;
             apps::RefineRun run;
             {
               py::gil_scoped_release release;
               inputs = apps::LoadRefineInputs(args);
               run = apps::RunRefiner(*self.refiner, inputs, args.sequence);
               if (out) {
                 apps::WriteRefined(out->path(), inputs, run);
                 out->Commit();
               }
             }
             py::dict refined;
             for (size_t i = 0; i < inputs.size(); ++i) {
               refined[py::str(inputs[i].id)] = AnnotationFromDetections(run.refined[i], DimensionOrder::kHwl);
             }
             return py::make_tuple(refined, SummaryDict(run, inputs.size()));
           },
           "kitti_root"_a, "split"_a, "det_dir"_a, "out_dir"_a = py::none(), "sidecar_dir"_a = py::none(),
           "overwrite"_a = false,
           "`monolss refine` on files: the frames of split with DET_DIR/<id>.txt (and sidecars), calibrations and "
           "image sizes from kitti_root. With out_dir, writes the same files as the command. Returns "
           "({id: refined annotation}, summary).");
}

// ---- detection

struct PyDetector {
  std::unique_ptr<detect::Detector> detector;
};

// The camera of Detector.detect: P2 (a (3,4) matrix, a KITTI calibration, or an OpenCV/ROS camera
// YAML file) or intrinsics ((fx, fy, cx, cy) or a (3,3) K), with optional OpenCV distortion.
Camera DetectCamera(const py::object& P2, const py::object& intrinsics, const py::object& distortion) {
  if (P2.is_none() == intrinsics.is_none()) throw Error("give the camera as P2 or as intrinsics (one of them)");
  Camera camera;
  if (!P2.is_none()) {
    camera = py::isinstance<py::str>(P2) ? ReadCameraFile(P2.cast<std::string>())
                                         : CameraFromCalibration(CameraFrom(P2, "P2"));
  } else {
    const auto k = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(intrinsics);
    if (k && k.ndim() == 1 && k.shape(0) == 4) {
      camera.fx = k.at(0), camera.fy = k.at(1), camera.cx = k.at(2), camera.cy = k.at(3);
    } else if (k && k.ndim() == 2 && k.shape(0) == 3 && k.shape(1) == 3) {
      std::array<double, 9> values;
      std::copy(k.data(), k.data() + 9, values.begin());
      const std::optional<Camera> pinhole = CameraFromMatrix(values);
      if (!pinhole) throw Error("intrinsics: expected K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
      camera = *pinhole;
    } else {
      throw Error("intrinsics: expected (fx, fy, cx, cy) or a (3, 3) camera matrix");
    }
  }
  if (!distortion.is_none()) {
    const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(distortion);
    if (!d || d.ndim() != 1) throw Error("distortion: expected OpenCV's coefficients (k1, k2, p1, p2[, k3, ...])");
    camera.distortion.assign(d.data(), d.data() + d.shape(0));
  }
  return camera;
}

void BindDetection(py::module_& m) {
  m.def("read_image", [](const std::string& path) {
        cv::Mat image;
        {
          py::gil_scoped_release release;
          image = ReadImage(path);
        }
        py::array_t<uint8_t> array({py::ssize_t{image.rows}, py::ssize_t{image.cols}, py::ssize_t{3}});
        for (int r = 0; r < image.rows; ++r) std::memcpy(array.mutable_data(r, 0, 0), image.ptr(r), image.cols * 3);
        return array;
      }, "path"_a, "Reads a PNG or JPEG as an HxWx3 uint8 BGR array (what Detector.detect takes).");
  py::class_<PyDetector>(m, "Detector", "MonoLSS on oneDNN (no LibTorch), from an official checkpoint.")
      .def(py::init([](const std::string& weights, int threads, double threshold, const std::string& virtual_camera,
                       double virtual_focal) {
             if (!(threshold >= 0 && threshold <= 1)) throw Error("threshold: must be in [0, 1]");
             if (threads < 0) throw Error("threads: must be 0 (one per core) or more");
             detect::DetectorOptions options;
             options.weights_path = weights;
             options.num_threads = threads;
             options.score_threshold = threshold;
             options.virtual_camera.mode = detect::ParseVirtualCameraMode(virtual_camera, "virtual_camera");
             options.virtual_camera.focal = virtual_focal;
             auto d = std::make_unique<PyDetector>();
             py::gil_scoped_release release;
             d->detector = std::make_unique<detect::Detector>(options);
             return d;
           }),
           "weights"_a, "threads"_a = 0, "threshold"_a = 0.2, "virtual_camera"_a = "auto",
           "virtual_focal"_a = detect::VirtualCameraOptions().focal,
           "weights: an official MonoLSS checkpoint (either torch.save format); threads: 0 for one per core; "
           "threshold: the heatmap score threshold. virtual_camera: 'auto' sees images whose focal length differs "
           "from the training camera's through a virtual camera of focal virtual_focal (docs/cameras.md), 'on' "
           "always, 'off' never.")
      .def("detect",
           [](const PyDetector& self, py::array_t<uint8_t, py::array::c_style> image, const py::object& P2,
              bool rgb, const py::object& intrinsics, const py::object& distortion) {
             if (image.ndim() != 3 || image.shape(2) != 3 || image.shape(0) < 1 || image.shape(1) < 1) {
               throw Error("image: expected an HxWx3 uint8 array");
             }
             const Camera camera = DetectCamera(P2, intrinsics, distortion);
             cv::Mat bgr(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)), CV_8UC3,
                         const_cast<uint8_t*>(image.data()));
             std::vector<Detection> detections;
             {
               py::gil_scoped_release release;
               cv::Mat input = bgr;
               if (rgb) cv::cvtColor(bgr, input, cv::COLOR_RGB2BGR);
               detections = self.detector->Detect(input, camera);
             }
             return AnnotationFromDetections(detections, DimensionOrder::kHwl);
           },
           "image"_a, "P2"_a = py::none(), "rgb"_a = false, py::kw_only(), "intrinsics"_a = py::none(),
           "distortion"_a = py::none(),
           "Detects objects in one image. image: HxWx3 uint8, BGR as OpenCV gives it (rgb=True for RGB). "
           "The camera: P2 (a (3,4) camera matrix, a KITTI calibration file, or an OpenCV/ROS camera YAML file) or "
           "intrinsics ((fx, fy, cx, cy) or a (3,3) K), with distortion (OpenCV's coefficients, removed in the "
           "preprocessing) if the lens has any. 2D boxes are in the image's (undistorted) pixels, 3D boxes in the "
           "camera's frame. Returns an annotation dict (dimensions h, w, l) "
           "with depth, depth_sigma and the 49 samples_depth, samples_sigma, samples_selection (N,49).");
}

// ---- synthetic data

void BindSynth(py::module_& m) {
  py::module_ synth = m.def_submodule("synth", "Synthetic KITTI-format scenes and predictions (docs/synthetic.md).");
  synth.def("scenes",
            [](const std::string& out, int frames, uint64_t seed, int first_id, const std::optional<std::pair<int, int>>& size,
               const std::vector<std::string>& classes, int threads, bool overwrite) {
              synth::SynthDatasetOptions options;
              options.num_frames = frames, options.seed = seed, options.first_id = first_id, options.num_threads = threads;
              options.scene.classes = classes;
              if (size) options.scene.width = size->first, options.scene.height = size->second;
              if (const std::string problem = options.Validate(); !problem.empty()) throw Error(problem);
              RunPaths().OutputDir("out", out).Check();
              OutputSet set("out", out, "synth scenes", overwrite);
              synth::SynthDatasetSummary s;
              {
                py::gil_scoped_release release;
                s = synth::WriteSynthDataset(set.path(), options);
                set.Commit();
              }
              return py::dict("frames"_a = s.frames, "objects"_a = s.objects, "dontcare"_a = s.dontcare, "seconds"_a = s.seconds);
            },
            "out"_a, "frames"_a = 100, "seed"_a = 0, "first_id"_a = 0, "size"_a = py::none(),
            "classes"_a = std::vector<std::string>{"Car", "Van", "Truck", "Pedestrian", "Cyclist"}, "threads"_a = 0,
            "overwrite"_a = false,
            "Writes a KITTI object root of rendered street scenes with exact labels (as `monolss synth scenes`). "
            "size: (width, height) for every frame, default each KITTI camera's own.");
  synth.def("predictions",
            [](const std::string& kitti_root, const std::string& split, const std::string& out, uint64_t seed,
               double false_positives, int threads, bool overwrite) {
              if (!(false_positives >= 0 && false_positives < 100)) throw Error("false_positives: must be in [0, 100)");
              const KittiRoot root(kitti_root);
              RunPaths().Input("the labels of kitti_root", root.LabelDir()).Input("split", root.SplitPath(split))
                  .OutputDir("out", out).Check();
              synth::SynthPredictionOptions options;
              options.seed = seed, options.false_positives_per_frame = false_positives, options.num_threads = threads;
              OutputSet set("out", out, "synth predictions", overwrite);
              synth::SynthPredictionSummary s;
              {
                py::gil_scoped_release release;
                s = synth::WriteSynthPredictions(kitti_root, split, set.path(), options);
                set.Commit();
              }
              return py::dict("frames"_a = s.frames, "detections"_a = s.detections);
            },
            "kitti_root"_a, "split"_a, "out"_a, "seed"_a = 0, "false_positives"_a = 0.6, "threads"_a = 0, "overwrite"_a = false,
            "Writes detector-like predictions (KITTI results + sidecars) for a split (as `monolss synth predictions`).");
}

}  // namespace

PYBIND11_MODULE(_monolss, m) {
  m.doc() = "monolss: MonoLSS detection, Ceres refinement and devkit-exact KITTI evaluation";
  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    } catch (const std::filesystem::filesystem_error& e) {  // permission, full disk: the user's to fix
      std::string paths = e.path1().string();
      if (!e.path2().empty()) paths += " -> " + e.path2().string();
      PyErr_SetString(error.ptr(), (paths + ": " + e.code().message()).c_str());
    }
  });
  BindEvaluation(m);
  BindRefinement(m);
  BindDetection(m);
  BindSynth(m);
}

}  // namespace monolss::python
