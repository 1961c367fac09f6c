#include "monolss/apps/pipeline/submission.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <future>

#include <fmt/format.h>

#include "monolss/apps/pipeline/submit_record.h"
#include "monolss/core/atomic_file.h"
#include "monolss/core/calibration.h"
#include "monolss/core/error.h"
#include "monolss/core/image_io.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_file.h"
#include "monolss/core/progress.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/split.h"
#include "monolss/core/submission.h"
#include "monolss/core/text_fields.h"
#include "monolss/geometry/refiner.h"
#include "monolss/nn/detect/detector.h"

namespace monolss::pipeline {
namespace fs = std::filesystem;
namespace {

std::vector<std::string> SplitIds(const KittiRoot& root, const std::string& split) {
  const std::vector<std::string> ids = root.ReadSplit(split);  // rejects duplicate ids
  if (ids.empty()) throw Error(root.SplitPath(split) + ": no ids");
  return ids;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The ids of this shard, and those of them without a result file yet.
struct Work {
  std::string dir;
  std::vector<std::string> ids, mine, todo;
};

Work PlanWork(const SubmissionOptions& o, const KittiRoot& root) {
  Work w;
  w.dir = o.WorkDir();
  w.ids = SplitIds(root, o.split);
  for (size_t i = o.shard_index; i < w.ids.size(); i += o.shard_count) w.mine.push_back(w.ids[i]);
  for (const std::string& id : w.mine) {
    if (!fs::exists(w.dir + "/" + id + ".txt")) w.todo.push_back(id);
  }
  if (!o.resume && w.todo.size() != w.mine.size()) {
    throw Error(fmt::format("{}: already holds {} of this run's files; pass --resume to continue, or "
                            "use an empty work directory",
                            w.dir, w.mine.size() - w.todo.size()));
  }
  return w;
}

// An id's calibration, once its image is known to exist; Error naming what is missing.
Calibration ReadCamera(const KittiRoot& root, const std::string& id) {
  const std::string image = root.ImagePath(id, KittiPart::kTesting), calib = root.CalibPath(id, KittiPart::kTesting);
  if (!fs::exists(calib)) throw Error("id " + id + ": missing calibration " + calib);
  Calibration camera = ReadCalibrationFile(calib);
  if (!fs::exists(image)) throw Error("id " + id + ": missing image " + image);
  return camera;
}

// Every id's files before the network loads, not hours later (with skip_missing, as the run
// reaches them: a missing one is then not an error).
std::map<std::string, Calibration> ReadCameras(const SubmissionOptions& o, const KittiRoot& root, const Work& w) {
  std::map<std::string, Calibration> cameras;
  if (o.skip_missing) return cameras;
  for (const std::string& id : w.todo) {
    try {
      cameras[id] = ReadCamera(root, id);
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + " (--skip-missing writes an empty file)");
    }
  }
  return cameras;
}

// Results of the earlier run are checked now, not after hours of detection.
void CheckEarlierResults(const Work& w) {
  for (const std::string& id : w.mine) {
    if (std::find(w.todo.begin(), w.todo.end(), id) != w.todo.end()) continue;
    const std::string done = w.dir + "/" + id + ".txt";
    const std::vector<SubmissionProblem> problems = CheckSubmissionText(ReadTextFile(done), done);
    if (!problems.empty()) {
      throw Error(FormatProblem(problems.front()) + " (a damaged result of the earlier run: delete " + done +
                  " and resume to detect it again)");
    }
  }
}

struct Loaded {
  std::string id;
  cv::Mat image;
  Calibration calib;
  std::string problem;  // why it could not be loaded
};

// One id's lines: detected, refined if asked, each box checked against what the server takes.
std::string ResultText(const Loaded& frame, const detect::Detector& detector, const geometry::Refiner* refiner,
                       SubmissionSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Detection> detections = detector.Detect(frame.image, frame.calib);
  if (refiner) {
    detections = refiner->RefineImage({frame.id, frame.calib.P2(), frame.image.cols, frame.image.rows, detections});
  }
  summary->detect_seconds += SecondsSince(t0);
  std::string text;
  for (const Detection& d : detections) {
    std::string reason;
    const auto line = SubmissionLine(d.object, frame.image.cols, frame.image.rows, &reason);
    if (!line) {
      ++summary->dropped[reason];
      continue;
    }
    text += *line + "\n";
    ++summary->objects;
  }
  return text;
}

void DetectAll(const SubmissionOptions& o, const KittiRoot& root, const Work& w,
               const std::map<std::string, Calibration>& cameras, const std::function<void()>& after_load,
               SubmissionSummary* summary) {
  detect::DetectorOptions options;
  options.weights_path = o.weights;
  options.num_threads = o.threads;
  options.score_threshold = o.threshold;
  const detect::Detector detector(options);
  if (after_load) after_load();
  geometry::RefineOptions refine_options;
  refine_options.num_threads = 1;
  const geometry::Refiner refiner(refine_options);
  const auto load = [&](const std::string& id) {
    Loaded l{id, {}, {}, ""};
    try {
      const auto known = cameras.find(id);
      l.calib = known != cameras.end() ? known->second : ReadCamera(root, id);
      l.image = ReadImage(root.ImagePath(id, KittiPart::kTesting));
    } catch (const Error& e) {
      l.problem = e.what();
    }
    return l;
  };
  Progress progress(fmt::format("submit {}/{}", o.shard_index, o.shard_count), static_cast<int>(w.todo.size()));
  // Decoding the next image overlaps with the network on this one.
  std::future<Loaded> next;
  if (!w.todo.empty()) next = std::async(std::launch::async, load, w.todo[0]);
  for (size_t i = 0; i < w.todo.size(); ++i) {
    const Loaded frame = next.get();
    if (i + 1 < w.todo.size()) next = std::async(std::launch::async, load, w.todo[i + 1]);
    std::string text;
    if (!frame.problem.empty()) {
      if (!o.skip_missing) throw Error(frame.problem + " (--skip-missing writes an empty file)");
      summary->skipped.push_back(frame.problem);
    } else {
      text = ResultText(frame, detector, o.refine ? &refiner : nullptr, summary);
    }
    WriteFileAtomically(w.dir + "/" + frame.id + ".txt", text);
    ++summary->written;
    progress.Advance();
  }
  progress.Finish();
}

}  // namespace

void SubmissionOptions::Validate() const {
  if (weights.empty() || kitti_root.empty()) throw Error("submit needs --weights and --kitti-root (or the merge subcommand)");
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) {
    throw Error(fmt::format("shard {}/{}: need 0 <= I < N", shard_index, shard_count));
  }
  if (shard_count > 1 && work_dir.empty()) throw Error("a shard needs --work-dir (its part)");
  if (shard_count == 1 && out.empty()) throw Error("give --out submission.zip");
  if (!(threshold >= 0 && threshold <= 1)) throw Error("--threshold: expected 0..1, got " + std::to_string(threshold));
  if (threads < 0) throw Error("--threads: expected 0 (one per core) or more, got " + std::to_string(threads));
}

SubmissionSummary RunSubmission(const SubmissionOptions& o, const std::function<void()>& after_load) {
  o.Validate();
  const KittiRoot root(o.kitti_root);
  RunPaths()
      .Input("--weights", o.weights)
      .Input("the testing images of --kitti-root", root.ImageDir(KittiPart::kTesting))
      .Input("the testing calibrations of --kitti-root", root.CalibDir(KittiPart::kTesting))
      .Input("--split", root.SplitPath(o.split))
      .OutputFile("--out", o.out)
      .OutputDir("--work-dir", o.WorkDir())
      .Check();
  CheckReplaceable("--out", o.out, IsZipArchive, o.overwrite);
  const Work w = PlanWork(o, root);
  const std::map<std::string, Calibration> cameras = ReadCameras(o, root, w);
  EnsureDirectory(w.dir);
  const SubmitSettings settings{o.weights, o.threshold, o.refine, o.skip_missing, w.ids, o.shard_index, o.shard_count};
  RecordOrCheckSubmitRun(w.dir, MakeSubmitRecord(settings), w.todo.size() != w.mine.size());
  CheckEarlierResults(w);

  const auto start = std::chrono::steady_clock::now();
  SubmissionSummary summary;
  summary.ids = static_cast<int>(w.ids.size());
  summary.already_done = static_cast<int>(w.mine.size() - w.todo.size());
  DetectAll(o, root, w, cameras, after_load, &summary);
  if (o.shard_count == 1) WriteSubmissionZip(o.out, w.ids, w.dir);  // checked before it replaces an earlier archive
  summary.seconds = SecondsSince(start);
  return summary;
}

MergeSummary RunMerge(const MergeOptions& o) {
  // The split by name in ROOT/ImageSets, or a file of ids.
  const std::vector<std::string> ids = o.kitti_root.empty() ? ReadSplitFile(o.split) : SplitIds(KittiRoot(o.kitti_root), o.split);
  RunPaths paths;
  for (const std::string& part : o.parts) paths.Input("--parts", part);
  paths.OutputFile("--out", o.out).Check();
  CheckReplaceable("--out", o.out, IsZipArchive, o.overwrite);
  MergeSummary summary;
  summary.recorded = CheckSubmitPartsAgree(o.parts);
  std::vector<std::string> files, missing, doubled;
  for (const std::string& id : ids) {
    std::vector<std::string> found;
    for (const std::string& part : o.parts) {
      if (fs::exists(part + "/" + id + ".txt")) found.push_back(part + "/" + id + ".txt");
    }
    if (found.empty()) missing.push_back(id);
    if (found.size() > 1) doubled.push_back(id + " (" + found[0] + ", " + found[1] + ")");
    files.push_back(found.empty() ? "" : found[0]);
  }
  if (!missing.empty() || !doubled.empty()) {
    std::string message = fmt::format("the parts do not cover every id exactly once: {} missing, {} in "
                                      "more than one part",
                                      missing.size(), doubled.size());
    if (!missing.empty()) message += "; first missing: " + missing[0];
    if (!doubled.empty()) message += "; first doubled: " + doubled[0];
    throw Error(message);
  }
  WriteSubmissionZip(o.out, ids, files);  // checked before it replaces an earlier archive
  summary.ids = static_cast<int>(ids.size());
  summary.parts = static_cast<int>(o.parts.size());
  return summary;
}

}  // namespace monolss::pipeline
