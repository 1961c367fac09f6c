// monolss.synth: synthetic KITTI-format scenes and predictions, the pipelines of `monolss synth`
// (apps/pipeline/synthetic.h) with their defaults.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "monolss/apps/pipeline/synthetic.h"

namespace monolss::python {
namespace py = pybind11;
using namespace pybind11::literals;

void BindSynthetic(py::module_& m) {
  py::module_ synth = m.def_submodule("synth", "Synthetic KITTI-format scenes and predictions (docs/synthetic.md).");
  const pipeline::SceneSetOptions scene_defaults;
  synth.def("scenes",
            [](const std::string& out, int frames, uint64_t seed, int first_id, const std::optional<std::pair<int, int>>& size,
               const std::vector<std::string>& classes, int threads, bool overwrite) {
              pipeline::SceneSetOptions options;
              options.out = out, options.frames = frames, options.seed = seed, options.first_id = first_id;
              options.size = size, options.classes = classes, options.threads = threads, options.overwrite = overwrite;
              py::gil_scoped_release release;
              const synth::SynthDatasetSummary s = pipeline::RunSceneSet(options);
              py::gil_scoped_acquire acquire;
              return py::dict("frames"_a = s.frames, "objects"_a = s.objects, "dontcare"_a = s.dontcare, "seconds"_a = s.seconds);
            },
            "out"_a, "frames"_a = scene_defaults.frames, "seed"_a = scene_defaults.seed, "first_id"_a = scene_defaults.first_id,
            "size"_a = py::none(), "classes"_a = scene_defaults.classes, "threads"_a = scene_defaults.threads,
            "overwrite"_a = false,
            "Writes a KITTI object root of rendered street scenes with exact labels (as `monolss synth scenes`). "
            "size: (width, height) for every frame, 64..8192 each; default each KITTI camera's own.");
  const pipeline::PredictionSetOptions prediction_defaults;
  synth.def("predictions",
            [](const std::string& kitti_root, const std::string& split, const std::string& out, uint64_t seed,
               double false_positives, int threads, bool overwrite) {
              pipeline::PredictionSetOptions options;
              options.kitti_root = kitti_root, options.split = split, options.out = out, options.seed = seed;
              options.false_positives = false_positives, options.threads = threads, options.overwrite = overwrite;
              py::gil_scoped_release release;
              const synth::SynthPredictionSummary s = pipeline::RunPredictionSet(options);
              py::gil_scoped_acquire acquire;
              return py::dict("frames"_a = s.frames, "detections"_a = s.detections);
            },
            "kitti_root"_a, "split"_a, "out"_a, "seed"_a = prediction_defaults.seed,
            "false_positives"_a = prediction_defaults.false_positives, "threads"_a = prediction_defaults.threads,
            "overwrite"_a = false,
            "Writes detector-like predictions (KITTI results + sidecars) for a split (as `monolss synth predictions`).");
}

}  // namespace monolss::python
