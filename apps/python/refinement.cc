// monolss.Refiner: the refinement pipeline (apps/pipeline/refinement.h) on frames in memory
// and on files, with the settings and defaults of `monolss refine`.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "annotations.h"
#include "bindings.h"
#include "monolss/apps/pipeline/refinement.h"
#include "monolss/core/error.h"

namespace monolss::python {
namespace py = pybind11;
using namespace pybind11::literals;

namespace {

struct PyRefiner {
  pipeline::RefineSettings settings;
  std::optional<geometry::Refiner> refiner;
};

py::dict SummaryDict(const pipeline::RefineRun& run) {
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
  d["text"] = run.BriefReport();
  d["outcome"] = py::array(py::cast(outcome));
  d["cost_before"] = py::array(py::cast(cost_before));
  d["cost_after"] = py::array(py::cast(cost_after));
  d["depth_change"] = py::array(py::cast(depth_change));
  d["problem"] = py::array(py::cast(frame));
  d["seconds"] = run.seconds;
  return d;
}

std::vector<geometry::RefineInput> InputsFrom(const py::sequence& frames, DimensionOrder order) {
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
  std::vector<std::vector<KittiObject>> objects(inputs.size());
  for (size_t i = 0; i < inputs.size(); ++i) {
    for (const Detection& d : inputs[i].detections) objects[i].push_back(d.object);
  }
  CheckDimensionOrder(objects, "frames", order);
  return inputs;
}

}  // namespace

void BindRefinement(py::module_& m) {
  const pipeline::RefineSettings defaults;
  py::class_<PyRefiner>(m, "Refiner", "The Ceres refiner of `monolss refine` (docs/refinement.md), with its settings.")
      .def(py::init([](const std::vector<std::string>& enable, const std::vector<std::string>& disable,
                       const std::map<std::string, double>& sigmas, const std::string& loss, double loss_scale,
                       const std::optional<int>& max_iterations, int threads, bool use_depth_samples,
                       double depth_sigma_scale, bool sequence, const std::optional<int>& window) {
             auto r = std::make_unique<PyRefiner>();
             pipeline::RefineSettings& s = r->settings;
             s.enable = enable, s.disable = disable;
             for (const auto& [term, sigma] : sigmas) s.sigmas.emplace_back(term, sigma);
             s.loss = loss, s.loss_scale = loss_scale, s.threads = threads, s.use_depth_samples = use_depth_samples;
             s.depth_sigma_scale = depth_sigma_scale, s.sequence = sequence;
             if (max_iterations) {
               if (*max_iterations < 1) throw Error("max_iterations: must be 1 or more (None: the default)");
               s.max_iterations = *max_iterations;
             }
             if (window) {
               if (*window < 0) throw Error("window: must be 0 (the whole recording) or more (None: the default)");
               s.window = *window;
             }
             r->refiner.emplace(s.RefinerOptions());
             return r;
           }),
           py::kw_only(), "enable"_a = std::vector<std::string>{}, "disable"_a = std::vector<std::string>{},
           "sigmas"_a = std::map<std::string, double>{}, "loss"_a = defaults.loss, "loss_scale"_a = defaults.loss_scale,
           "max_iterations"_a = py::none(), "threads"_a = defaults.threads,
           "use_depth_samples"_a = defaults.use_depth_samples, "depth_sigma_scale"_a = defaults.depth_sigma_scale,
           "sequence"_a = defaults.sequence, "window"_a = py::none(),
           "The settings of `monolss refine`, with its defaults: terms to enable and disable, sigmas per term "
           "({'ground': 0.3}), the robust loss and its scale, threads. max_iterations None: 100 per image, 1000 "
           "with sequence. sequence: one problem per recording, with one ground plane per window frames (None: 30 "
           "for one's own frames, 0 (the whole recording) for a KITTI root).")
      .def("__repr__",
           [](const PyRefiner& self) {
             const pipeline::RefineSettings& s = self.settings;
             py::dict sigmas;
             for (const auto& [term, sigma] : s.sigmas) sigmas[py::str(term)] = sigma;
             const py::object none = py::none();
             return py::str("Refiner(enable={!r}, disable={!r}, sigmas={!r}, loss={!r}, loss_scale={!r}, "
                            "max_iterations={!r}, threads={!r}, use_depth_samples={!r}, depth_sigma_scale={!r}, "
                            "sequence={!r}, window={!r})")
                 .format(s.enable, s.disable, sigmas, s.loss, s.loss_scale,
                         s.max_iterations ? py::cast(s.max_iterations) : none, s.threads, s.use_depth_samples,
                         s.depth_sigma_scale, s.sequence, s.window >= 0 ? py::cast(s.window) : none);
           })
      .def("refine",
           [](const PyRefiner& self, const py::sequence& frames, const std::string& dimensions) {
             const DimensionOrder order = ParseDimensionOrder(dimensions);
             const std::vector<geometry::RefineInput> inputs = InputsFrom(frames, order);
             pipeline::RefineRun run;
             {
               py::gil_scoped_release release;
               run = pipeline::RefineFrames(*self.refiner, inputs, self.settings, false);
             }
             py::list refined;
             for (const auto& detections : run.refined) refined.append(AnnotationFromDetections(detections, order));
             return py::make_tuple(refined, SummaryDict(run));
           },
           "frames"_a, py::kw_only(), "dimensions"_a,
           "Refines frames in memory, as one's own frames. frames: dicts with P2 (3,4), width, height, id "
           "(optional) and detections (an annotation dict as evaluate_frames takes, with optional depth_sigma (N,) "
           "and samples_depth, samples_sigma, samples_selection (N,49)). dimensions (required): 'hwl' or 'lhw', "
           "as evaluate_frames takes it; the refined annotations keep it. Returns (refined annotations, summary).")
      .def("refine_dir",
           [](const PyRefiner& self, const std::optional<std::string>& kitti_root, const std::optional<std::string>& split,
              const std::optional<std::string>& det_dir, const std::optional<std::string>& out_dir,
              const std::optional<std::string>& sidecar_dir, const std::optional<std::string>& image_sizes,
              bool overwrite) {
             if (!det_dir) throw Error("refine_dir: det_dir is required");
             pipeline::RefinementOptions options;
             options.files.kitti_root = kitti_root.value_or(""), options.files.split = split.value_or("");
             options.files.det_dir = *det_dir, options.files.sidecar_dir = sidecar_dir.value_or("");
             options.files.image_sizes = image_sizes.value_or("");
             options.settings = self.settings;
             options.out_dir = out_dir.value_or(""), options.overwrite = overwrite;
             pipeline::Refinement result;
             {
               py::gil_scoped_release release;
               result = pipeline::RunRefinement(options);
             }
             py::dict refined;
             for (size_t i = 0; i < result.inputs.size(); ++i) {
               refined[py::str(result.inputs[i].id)] = AnnotationFromDetections(result.run.refined[i], DimensionOrder::kHwl);
             }
             return py::make_tuple(refined, SummaryDict(result.run));
           },
           "kitti_root"_a = py::none(), "split"_a = py::none(), "det_dir"_a = py::none(), "out_dir"_a = py::none(),
           "sidecar_dir"_a = py::none(), "image_sizes"_a = py::none(), "overwrite"_a = false,
           "`monolss refine` on files: the frames of split with DET_DIR/<id>.txt (and sidecars), calibrations and "
           "image sizes from kitti_root; without kitti_root (and split), DET_DIR is `monolss detect`'s output for "
           "one's own images or video. With out_dir, writes the same files as the command. Returns "
           "({id: refined annotation}, summary).");
}

}  // namespace monolss::python
