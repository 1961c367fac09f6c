// The submission pipeline under `monolss submit`: every id of a testing split detected (and
// refined), each id's validated lines written atomically into a work directory (resumable; one
// shard of several), then one deterministic, checked zip. And the merge of shards' work
// directories into one archive.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace monolss::pipeline {

struct SubmissionOptions {
  std::string weights;     // an official MonoLSS checkpoint
  std::string kitti_root;  // testing/image_2 and testing/calib
  std::string split = "test";  // a name in ROOT/ImageSets or a file of ids
  std::string out;         // the zip; not written by a shard of several
  std::string work_dir;    // each id's result file; default OUT.work
  int shard_index = 0, shard_count = 1;  // this run's part: every N-th id from the I-th
  double threshold = 0.2;  // heatmap score threshold
  int threads = 0;         // 0: one per core
  bool refine = false;     // refine the boxes with the Ceres refiner first
  bool resume = false;     // ids with a file in the work directory are done
  bool skip_missing = false;  // an id without calibration or readable image gets an empty file
  bool overwrite = false;     // replace a file at `out` that is not an earlier archive

  // Throws Error for options that do not go together or are out of range.
  void Validate() const;
  std::string WorkDir() const { return work_dir.empty() ? out + ".work" : work_dir; }
};

struct SubmissionSummary {
  int ids = 0;           // the whole split
  int written = 0;       // result files this run wrote
  int already_done = 0;  // this shard's ids done by an earlier run
  int objects = 0;
  double seconds = 0, detect_seconds = 0;  // all, and the network (and refiner) alone
  std::map<std::string, int> dropped;      // detections left out of the archive, by reason
  std::vector<std::string> skipped;        // with skip_missing: why an id got an empty file
};

// after_load runs once the detector has loaded (see RunDetection). Throws Error.
SubmissionSummary RunSubmission(const SubmissionOptions& options, const std::function<void()>& after_load = {});

struct MergeOptions {
  std::vector<std::string> parts;  // the shards' work directories
  std::string out;                 // the zip
  std::string kitti_root;          // for the split by name
  std::string split = "test";      // a name (with kitti_root) or a file of ids
  bool overwrite = false;          // replace a file at `out` that is not an earlier archive
};

struct MergeSummary {
  int ids = 0, parts = 0;
  bool recorded = false;  // the parts are monolss work directories (their settings were compared)
};

MergeSummary RunMerge(const MergeOptions& options);

}  // namespace monolss::pipeline
