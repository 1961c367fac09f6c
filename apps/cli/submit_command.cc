// monolss submit: a KITTI test-server submission from a testing set (the pipeline of
// apps/pipeline/submission.h): detection (and refinement), validated lines written atomically per
// id into a work directory (resumable, shardable), then one deterministic zip. `monolss submit
// merge` joins the work directories of shards.
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "apps/cli/command.h"
#include "apps/cli/option_checks.h"
#include "apps/cli/process.h"
#include "monolss/apps/pipeline/submission.h"
#include "monolss/core/error.h"

namespace monolss::apps {
namespace {

struct SubmitArgs {
  pipeline::SubmissionOptions submission;  // its shard: from --shard or the environment
  std::string shard;
  int shard_count = 0;
  pipeline::MergeOptions merge;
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
void SelectShard(const SubmitArgs& args, pipeline::SubmissionOptions* o) {
  if (!args.shard.empty()) {
    int used = 0;
    if (std::sscanf(args.shard.c_str(), "%d/%d%n", &o->shard_index, &o->shard_count, &used) != 2 ||
        used != static_cast<int>(args.shard.size())) {
      throw Error("--shard: expected I/N, got '" + args.shard + "'");
    }
  } else if (std::getenv("SLURM_ARRAY_TASK_ID") && std::getenv("SLURM_ARRAY_TASK_COUNT")) {
    o->shard_index = EnvInt("SLURM_ARRAY_TASK_ID", 0) - EnvInt("SLURM_ARRAY_TASK_MIN", 0);
    o->shard_count = EnvInt("SLURM_ARRAY_TASK_COUNT", 1);
  } else if (std::getenv("JOB_COMPLETION_INDEX")) {
    if (args.shard_count < 1) throw Error("JOB_COMPLETION_INDEX is set: give --shard-count N");
    o->shard_index = EnvInt("JOB_COMPLETION_INDEX", 0);
    o->shard_count = args.shard_count;
  }
}

int RunSubmit(const SubmitArgs& args) {
  pipeline::SubmissionOptions options = args.submission;
  SelectShard(args, &options);
  const pipeline::SubmissionSummary s = pipeline::RunSubmission(options, ReleaseLoadingMemory);
  for (const auto& [reason, n] : s.dropped) std::printf("dropped %d detection(s): %s\n", n, reason.c_str());
  for (const std::string& skipped : s.skipped) std::printf("skipped (empty file written): %s\n", skipped.c_str());
  // Everything but the network (and refiner): loading, validation, writing, the zip and its check.
  std::printf("%d images (%d already done), %d objects written in %.1f s (%.2f images/s); "
              "detection%s %.1f s, everything else %.1f%%\n",
              s.written, s.already_done, s.objects, s.seconds, s.seconds > 0 ? s.written / s.seconds : 0,
              options.refine ? " and refinement" : "", s.detect_seconds,
              s.seconds > 0 ? 100 * (s.seconds - s.detect_seconds) / s.seconds : 0.0);
  if (options.shard_count > 1) {
    std::printf("shard %d/%d done in %s; join the shards with `monolss submit merge`\n", options.shard_index,
                options.shard_count, options.WorkDir().c_str());
  } else {
    std::printf("wrote %s: %d files, checked\n", options.out.c_str(), s.ids);
  }
  return 0;
}

int RunMerge(const SubmitArgs& args) {
  const pipeline::MergeSummary s = pipeline::RunMerge(args.merge);
  std::printf("wrote %s: %d files from %d parts, checked%s\n", args.merge.out.c_str(), s.ids, s.parts,
              s.recorded ? "" : " (the parts are not monolss submit work directories: their lines are checked, "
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
  command->add_option("--weights", args->submission.weights, "An official MonoLSS checkpoint");
  command->add_option("--kitti-root", args->submission.kitti_root, "KITTI root with testing/image_2, testing/calib");
  command->add_option("--split", args->submission.split, "Split name in ROOT/ImageSets or a file of ids")->capture_default_str();
  command->add_option("--out", args->submission.out, "The submission zip")->check(NotEmpty());
  command->add_option("--work-dir", args->submission.work_dir, "Where each id's result file goes (default OUT.work)")->check(NotEmpty());
  command->add_flag("--refine", args->submission.refine, "Refine the boxes with the Ceres refiner first");
  command->add_flag("--resume", args->submission.resume, "Continue a run: ids with a file in the work directory are done");
  command->add_option("--shard", args->shard, "This run's part I/N (0-based I): every N-th id from the I-th");
  command->add_option("--shard-count", args->shard_count, "N for JOB_COMPLETION_INDEX (Kubernetes indexed Jobs)")->check(AtLeast(1));
  command->add_flag("--skip-missing", args->submission.skip_missing,
                    "An id without calibration or readable image gets an empty file (listed) instead of stopping");
  command->add_option("--threshold", args->submission.threshold, "Heatmap score threshold")->capture_default_str()->check(InRange(0, 1));
  command->add_flag("--overwrite", args->submission.overwrite,
                    "Replace a file at --out that is not an earlier submission archive");
  command->add_option("--threads", args->submission.threads, "Threads (0: one per core)")->check(AtLeast(0));

  CLI::App* merge = command->add_subcommand("merge", "Join the work directories of shards into one archive");
  merge->add_option("--parts", args->merge.parts, "The shards' work directories")->required()->expected(1, -1);
  merge->add_option("--out", args->merge.out, "The submission zip")->required()->check(NotEmpty());
  merge->add_option("--kitti-root", args->merge.kitti_root, "KITTI root (for the split by name)");
  merge->add_flag("--overwrite", args->merge.overwrite, "Replace a file at --out that is not an earlier archive");
  merge->add_option("--split", args->merge.split, "Split name (with --kitti-root) or a file of ids")->capture_default_str();
  command->require_subcommand(0, 1);
  return [args, merge] { return merge->parsed() ? RunMerge(*args) : RunSubmit(*args); };
}

}  // namespace monolss::apps
