// monolss.synth: synthetic KITTI-format scenes and predictions (as `monolss synth`).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_set.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/synth/synth_dataset.h"
#include "monolss/core/synth/synth_predictions.h"

namespace monolss::python {
namespace py = pybind11;
using namespace pybind11::literals;

void BindSynthetic(py::module_& m) {
  py::module_ synth = m.def_submodule("synth", "Synthetic KITTI-format scenes and predictions (docs/synthetic.md).");
  synth.def("scenes",
            [](const std::string& out, int frames, uint64_t seed, int first_id, const std::optional<std::pair<int, int>>& size,
               const std::vector<std::string>& classes, int threads, bool overwrite) {
              synth::SynthDatasetOptions options;
              options.num_frames = frames, options.seed = seed, options.first_id = first_id, options.num_threads = threads;
              options.scene.classes = classes;
              if (size) {
                if (size->first <= 0 || size->second <= 0) {  // as the command refuses 0x0
                  throw Error("size: expected (width, height) in pixels, got (" + std::to_string(size->first) + ", " +
                              std::to_string(size->second) + ")");
                }
                options.scene.width = size->first, options.scene.height = size->second;
              }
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

}  // namespace monolss::python
