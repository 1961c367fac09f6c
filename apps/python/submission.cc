// monolss.submit and monolss.submit_merge: the submission pipeline of `monolss submit`
// (apps/pipeline/submission.h), with its defaults.
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "monolss/apps/pipeline/submission.h"

namespace monolss::python {
namespace py = pybind11;
using namespace pybind11::literals;

void BindSubmission(py::module_& m) {
  const pipeline::SubmissionOptions defaults;
  m.def("submit",
        [](const std::string& weights, const std::string& kitti_root, const std::string& out, const std::string& split,
           const std::string& work_dir, int shard_index, int shard_count, double threshold, int threads, bool refine,
           bool resume, bool skip_missing, bool overwrite) {
          pipeline::SubmissionOptions o;
          o.weights = weights, o.kitti_root = kitti_root, o.out = out, o.split = split, o.work_dir = work_dir;
          o.shard_index = shard_index, o.shard_count = shard_count, o.threshold = threshold, o.threads = threads;
          o.refine = refine, o.resume = resume, o.skip_missing = skip_missing, o.overwrite = overwrite;
          py::gil_scoped_release release;
          const pipeline::SubmissionSummary s = pipeline::RunSubmission(o);
          py::gil_scoped_acquire acquire;
          return py::dict("ids"_a = s.ids, "written"_a = s.written, "already_done"_a = s.already_done,
                          "objects"_a = s.objects, "seconds"_a = s.seconds, "dropped"_a = s.dropped,
                          "skipped"_a = s.skipped);
        },
        "weights"_a, "kitti_root"_a, "out"_a = "", py::kw_only(), "split"_a = defaults.split, "work_dir"_a = "",
        "shard_index"_a = defaults.shard_index, "shard_count"_a = defaults.shard_count,
        "threshold"_a = defaults.threshold, "threads"_a = defaults.threads, "refine"_a = false, "resume"_a = false,
        "skip_missing"_a = false, "overwrite"_a = false,
        "`monolss submit`: detects (refine=True: and refines) every id of the testing split, writes each id's "
        "validated lines into work_dir (default OUT.work; resumable with resume=True; a shard of shard_count with "
        "its own work_dir), then the checked zip at out. Returns the counts.");
  m.def("submit_merge",
        [](const std::vector<std::string>& parts, const std::string& out, const std::string& kitti_root,
           const std::string& split, bool overwrite) {
          pipeline::MergeOptions o;
          o.parts = parts, o.out = out, o.kitti_root = kitti_root, o.split = split, o.overwrite = overwrite;
          py::gil_scoped_release release;
          const pipeline::MergeSummary s = pipeline::RunMerge(o);
          py::gil_scoped_acquire acquire;
          return py::dict("ids"_a = s.ids, "parts"_a = s.parts, "recorded"_a = s.recorded);
        },
        "parts"_a, "out"_a, py::kw_only(), "kitti_root"_a = "", "split"_a = pipeline::MergeOptions().split,
        "overwrite"_a = false, "`monolss submit merge`: joins the shards' work directories into one checked archive.");
}

}  // namespace monolss::python
