// monolss submit: a KITTI test-server submission from a testing set — detection (and refinement),
// validated lines written atomically per id into a work directory (resumable, shardable), then
// one deterministic zip. `monolss submit merge` joins the work directories of shards.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <map>
#include <memory>

#include <fmt/format.h>

#include "apps/command.h"
#include "apps/option_checks.h"
#include "apps/submit_record.h"
#include "monolss/core/image_io.h"
#include "monolss/core/atomic_file.h"
#include "monolss/core/calibration.h"
#include "monolss/core/error.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/progress.h"
#include "monolss/core/split.h"
#include "monolss/core/text_fields.h"
#include "monolss/core/submission.h"
#include "monolss/geometry/refiner.h"
#include "monolss/nn/detect/detector.h"

namespace monolss::apps {
namespace fs = std::filesystem;
namespace {

struct SubmitArgs {
  std::string weights, kitti_root, split = "test", out, work_dir, shard;
  int threads = 0, shard_count = 0;
  bool refine = false, resume = false, skip_missing = false;
  double threshold = 0.2;
  // merge
  std::vector<std::string> parts;
  std::string merge_out;
};

struct Shard {
  int index = 0, count = 1;
};

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  if (*end || n < 0) throw Error(std::string("environment variable ") + name + "='" + v + "' is not a number");
  return static_cast<int>(n);
}

// --shard I/N (0-based I), else a Slurm job array, else a Kubernetes indexed Job.
Shard SelectShard(const SubmitArgs& args) {
  Shard s;
  if (!args.shard.empty()) {
    int used = 0;
    if (std::sscanf(args.shard.c_str(), "%d/%d%n", &s.index, &s.count, &used) != 2 ||
        used != static_cast<int>(args.shard.size())) {
      throw Error("--shard: expected I/N, got '" + args.shard + "'");
    }
  } else if (std::getenv("SLURM_ARRAY_TASK_ID") && std::getenv("SLURM_ARRAY_TASK_COUNT")) {
    s.index = EnvInt("SLURM_ARRAY_TASK_ID", 0) - EnvInt("SLURM_ARRAY_TASK_MIN", 0);
    s.count = EnvInt("SLURM_ARRAY_TASK_COUNT", 1);
  } else if (std::getenv("JOB_COMPLETION_INDEX")) {
    if (args.shard_count < 1) throw Error("JOB_COMPLETION_INDEX is set: give --shard-count N");
    s.index = EnvInt("JOB_COMPLETION_INDEX", 0);
    s.count = args.shard_count;
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count) {
    throw Error(fmt::format("shard {}/{}: need 0 <= I < N", s.index, s.count));
  }
  return s;
}

std::vector<std::string> SplitIds(const KittiRoot& root, const std::string& split) {
  const std::vector<std::string> ids = root.ReadSplit(split);  // rejects duplicate ids
  if (ids.empty()) throw Error(root.SplitPath(split) + ": no ids");
  return ids;
}

struct Loaded {
  std::string id;
  cv::Mat image;
  Calibration calib;
  std::string problem;  // why it could not be loaded
};

int RunSubmit(const SubmitArgs& args) {
  if (args.weights.empty() || args.kitti_root.empty()) {
    throw Error("submit needs --weights and --kitti-root (or the merge subcommand)");
  }
  const KittiRoot root(args.kitti_root);
  const std::vector<std::string> ids = SplitIds(root, args.split);
  const Shard shard = SelectShard(args);
  if (shard.count > 1 && args.work_dir.empty()) throw Error("a shard needs --work-dir (its part)");
  if (shard.count == 1 && args.out.empty()) throw Error("give --out submission.zip");
  const std::string work = args.work_dir.empty() ? args.out + ".work" : args.work_dir;
  RunPaths()
      .Input("--weights", args.weights)
      .Input("the testing images of --kitti-root", root.ImageDir(KittiPart::kTesting))
      .Input("the testing calibrations of --kitti-root", root.CalibDir(KittiPart::kTesting))
      .Input("--split", root.SplitPath(args.split))
      .OutputFile("--out", args.out)
      .OutputDir("--work-dir", work)
      .Check();

  std::vector<std::string> mine, todo;
  for (size_t i = shard.index; i < ids.size(); i += shard.count) mine.push_back(ids[i]);
  for (const std::string& id : mine) {
    if (!fs::exists(work + "/" + id + ".txt")) todo.push_back(id);
  }
  if (!args.resume && todo.size() != mine.size()) {
    throw Error(fmt::format("{}: already holds {} of this run's files; pass --resume to continue, or "
                            "use an empty work directory",
                            work, mine.size() - todo.size()));
  }
  // An id's calibration, once its image is known to exist; Error naming what is missing.
  const auto read_camera = [&](const std::string& id) {
    const std::string image = root.ImagePath(id, KittiPart::kTesting), calib = root.CalibPath(id, KittiPart::kTesting);
    if (!fs::exists(calib)) throw Error("id " + id + ": missing calibration " + calib);
    Calibration camera = ReadCalibrationFile(calib);
    if (!fs::exists(image)) throw Error("id " + id + ": missing image " + image);
    return camera;
  };
  // Every id's files before the network loads, not hours later (with --skip-missing, as the run
  // reaches them: a missing one is then not an error).
  std::map<std::string, Calibration> cameras;
  if (!args.skip_missing) {
    for (const std::string& id : todo) {
      try {
        cameras[id] = read_camera(id);
      } catch (const Error& e) {
        throw Error(std::string(e.what()) + " (--skip-missing writes an empty file)");
      }
    }
  }
  EnsureDirectory(work);
  SubmitSettings settings{args.weights, args.threshold, args.refine, args.skip_missing, ids, shard.index, shard.count};
  RecordOrCheckSubmitRun(work, MakeSubmitRecord(settings), todo.size() != mine.size());
  // Results of the earlier run are checked now, not after hours of detection.
  for (const std::string& id : mine) {
    const std::string done = work + "/" + id + ".txt";
    if (std::find(todo.begin(), todo.end(), id) != todo.end()) continue;
    const std::vector<SubmissionProblem> problems = CheckSubmissionText(ReadTextFile(done), done);
    if (!problems.empty()) {
      throw Error(FormatProblem(problems.front()) + " (a damaged result of the earlier run: delete " + done +
                  " and resume to detect it again)");
    }
  }

  detect::DetectorOptions options;
  options.weights_path = args.weights;
  options.num_threads = args.threads;
  options.score_threshold = args.threshold;
  const detect::Detector detector(options);
  ReleaseLoadingMemory();
  geometry::RefineOptions refine_options;
  refine_options.num_threads = 1;
  const geometry::Refiner refiner(refine_options);

  const auto load = [&](const std::string& id) {
    Loaded l{id, {}, {}, ""};
    try {
      const auto known = cameras.find(id);
      l.calib = known != cameras.end() ? known->second : read_camera(id);
      l.image = ReadImage(root.ImagePath(id, KittiPart::kTesting));
    } catch (const Error& e) {
      l.problem = e.what();
    }
    return l;
  };

  Progress progress(fmt::format("submit {}/{}", shard.index, shard.count), static_cast<int>(todo.size()));
  const auto start = std::chrono::steady_clock::now();
  double detect_seconds = 0;
  int written = 0, objects = 0;
  std::map<std::string, int> dropped;
  std::vector<std::string> skipped;
  // Decoding the next image overlaps with the network on this one.
  std::future<Loaded> next;
  if (!todo.empty()) next = std::async(std::launch::async, load, todo[0]);
  for (size_t i = 0; i < todo.size(); ++i) {
    Loaded frame = next.get();
    if (i + 1 < todo.size()) next = std::async(std::launch::async, load, todo[i + 1]);
    std::string text;
    if (!frame.problem.empty()) {
      if (!args.skip_missing) throw Error(frame.problem + " (--skip-missing writes an empty file)");
      skipped.push_back(frame.problem);
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<Detection> detections = detector.Detect(frame.image, frame.calib);
      if (args.refine) {
        detections = refiner.RefineImage(
            {frame.id, frame.calib.P2(), frame.image.cols, frame.image.rows, detections});
      }
      detect_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (const Detection& d : detections) {
        std::string reason;
        const auto line = SubmissionLine(d.object, frame.image.cols, frame.image.rows, &reason);
        if (!line) {
          ++dropped[reason];
          continue;
        }
        text += *line + "\n";
        ++objects;
      }
    }
    WriteFileAtomically(work + "/" + frame.id + ".txt", text);
    ++written;
    progress.Advance();
  }
  progress.Finish();
  for (const auto& [reason, n] : dropped) std::printf("dropped %d detection(s): %s\n", n, reason.c_str());
  for (const std::string& s : skipped) std::printf("skipped (empty file written): %s\n", s.c_str());
  if (shard.count == 1) {
    WriteSubmissionZip(args.out, ids, work);  // checked before it replaces an earlier archive
  }
  // Everything but the network (and refiner): loading, validation, writing, the zip and its check.
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%d images (%zu already done), %d objects written in %.1f s (%.2f images/s); "
              "detection%s %.1f s, everything else %.1f%%\n",
              written, mine.size() - todo.size(), objects, seconds, seconds > 0 ? written / seconds : 0,
              args.refine ? " and refinement" : "", detect_seconds,
              seconds > 0 ? 100 * (seconds - detect_seconds) / seconds : 0.0);
  if (shard.count > 1) {
    std::printf("shard %d/%d done in %s; join the shards with `monolss submit merge`\n", shard.index,
                shard.count, work.c_str());
  } else {
    std::printf("wrote %s: %zu files, checked\n", args.out.c_str(), ids.size());
  }
  return 0;
}

int RunMerge(const SubmitArgs& args) {
  // The split by name in ROOT/ImageSets, or a file of ids.
  const std::vector<std::string> ids = args.kitti_root.empty()
                                           ? ReadSplitFile(args.split)
                                           : SplitIds(KittiRoot(args.kitti_root), args.split);
  RunPaths paths;
  for (const std::string& part : args.parts) paths.Input("--parts", part);
  paths.OutputFile("--out", args.merge_out).Check();
  const bool recorded = CheckSubmitPartsAgree(args.parts);
  std::vector<std::string> files;
  std::vector<std::string> missing, doubled;
  for (const std::string& id : ids) {
    std::vector<std::string> found;
    for (const std::string& part : args.parts) {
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
  WriteSubmissionZip(args.merge_out, ids, files);  // checked before it replaces an earlier archive
  std::printf("wrote %s: %zu files from %zu parts, checked%s\n", args.merge_out.c_str(), ids.size(),
              args.parts.size(), recorded ? "" : " (the parts are not monolss submit work directories: their lines are checked, "
                                                 "their settings cannot be)");
  return 0;
}

}  // namespace

CommandRunner SetupSubmitCommand(CLI::App* command) {
  auto args = std::make_shared<SubmitArgs>();
  command->footer(
      "Detects (and with --refine refines) every id of the split (default: ImageSets/test.txt, "
      "images and calibrations from ROOT/testing), writes each id's validated lines atomically "
      "into the work directory (default: OUT.work), then the zip. A killed run continues with "
      "--resume. Shards: --shard I/N (0-based), or SLURM_ARRAY_TASK_ID/COUNT, or "
      "JOB_COMPLETION_INDEX with --shard-count N; each shard fills its --work-dir, and `monolss "
      "submit merge` writes the archive. See docs/submission.md.");
  command->add_option("--weights", args->weights, "An official MonoLSS checkpoint");
  command->add_option("--kitti-root", args->kitti_root, "KITTI root with testing/image_2, testing/calib");
  command->add_option("--split", args->split, "Split name in ROOT/ImageSets or a file of ids")->capture_default_str();
  command->add_option("--out", args->out, "The submission zip");
  command->add_option("--work-dir", args->work_dir, "Where each id's result file goes (default OUT.work)");
  command->add_flag("--refine", args->refine, "Refine the boxes with the Ceres refiner first");
  command->add_flag("--resume", args->resume, "Continue a run: ids with a file in the work directory are done");
  command->add_option("--shard", args->shard, "This run's part I/N (0-based I): every N-th id from the I-th");
  command->add_option("--shard-count", args->shard_count, "N for JOB_COMPLETION_INDEX (Kubernetes indexed Jobs)")->check(AtLeast(1));
  command->add_flag("--skip-missing", args->skip_missing,
                    "An id without calibration or readable image gets an empty file (listed) instead of stopping");
  command->add_option("--threshold", args->threshold, "Heatmap score threshold")->capture_default_str()->check(InRange(0, 1));
  command->add_option("--threads", args->threads, "Threads (0: one per core)")->check(AtLeast(0));

  CLI::App* merge = command->add_subcommand("merge", "Join the work directories of shards into one archive");
  merge->add_option("--parts", args->parts, "The shards' work directories")->required()->expected(1, -1);
  merge->add_option("--out", args->merge_out, "The submission zip")->required();
  merge->add_option("--kitti-root", args->kitti_root, "KITTI root (for the split by name)");
  merge->add_option("--split", args->split, "Split name (with --kitti-root) or a file of ids")->capture_default_str();
  command->require_subcommand(0, 1);
  return [args, merge] { return merge->parsed() ? RunMerge(*args) : RunSubmit(*args); };
}

}  // namespace monolss::apps
