// monolss: monocular 3D detection on KITTI-style data (detection, refinement, evaluation,
// synthetic data, submissions and training), one subcommand per task. Nothing here loads
// LibTorch: `monolss train` hands over to the monolss-train program.
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include <glog/logging.h>

#include "apps/cli/command.h"
#include "apps/cli/process.h"
#include "apps/cli/run_command.h"
#include "apps/video/video_io.h"
#include "monolss/core/error.h"

namespace {

struct CommandEntry {
  const char* name;
  const char* summary;
  monolss::apps::CommandRunner (*setup)(CLI::App*);
};

const CommandEntry kCommands[] = {
    {"eval", "Evaluate KITTI-format results exactly like the official devkit",
     monolss::apps::SetupEvalCommand},
    {"detect", "Detect objects in 3D with MonoLSS (official checkpoints)",
     monolss::apps::SetupDetectCommand},
    {"submit", "Write a KITTI test-server submission zip (resumable, shardable)",
     monolss::apps::SetupSubmitCommand},
    {"train", "Train MonoLSS (LSS, HTL, official losses and schedule; checkpoints in the official format)",
     nullptr},
    {"refine", "Refine 3D boxes jointly with Ceres (2D boxes, depth uncertainty, ground, overlap)",
     monolss::apps::SetupRefineCommand},
    {"refine-eval", "Refine, then evaluate before and after side by side",
     monolss::apps::SetupRefineEvalCommand},
    {"check-submission", "Check that a submission zip is what the KITTI server accepts",
     monolss::apps::SetupCheckSubmissionCommand},
    {"synth", "Synthetic KITTI-format scenes and detector-like predictions",
     monolss::apps::SetupSynthCommand},
    {"demo", "Render synthetic KITTI scenes, predict, refine and evaluate them (the embedded default job)",
     monolss::apps::SetupDemoCommand},
};

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "train") {
    return monolss::apps::RunReportingErrors([&] { return monolss::apps::RunTrainProgram(argc - 1, argv + 1); });
  }
  monolss::apps::StartInterruptWatcher();
  // Ceres reports through glog. The refiner reports every outcome itself, so glog's warnings
  // ("Logging before InitGoogleLogging", residual dumps) would only be noise on stderr.
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = google::GLOG_FATAL;
  google::InitGoogleLogging(argv[0]);
  // FFmpeg's log likewise: its error lines become our messages (a damaged video frame), not noise.
  monolss::apps::RouteFfmpegLog();
  // Fresh memory is slow on these machines (page faults): keep large buffers mapped.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
  CLI::App app{"monolss: MonoLSS monocular 3D detection, refinement and KITTI evaluation in C++"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "monolss " MONOLSS_VERSION);
  std::map<CLI::App*, monolss::apps::CommandRunner> runners;
  for (const CommandEntry& entry : kCommands) {
    CLI::App* command = app.add_subcommand(entry.name, entry.summary);
    if (entry.setup) runners[command] = entry.setup(command);
  }
  int exit_code = 0;
  if (!monolss::apps::ParseCommandLine(app, argc, argv, &exit_code)) return exit_code;
  for (CLI::App* command : app.get_subcommands()) return monolss::apps::RunReportingErrors(runners.at(command));
  return 0;
}
