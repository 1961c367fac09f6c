// SIGINT and SIGTERM in the middle of a run: the run stops with 128 + the signal, removes its
// temporary outputs, and leaves every earlier result exactly as it was (detect, refine, eval,
// synth, submit); training saves a checkpoint to resume from.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <thread>

#include <gtest/gtest.h>

#include "monolss/core/kitti_label.h"
#include "monolss/core/submission.h"
#include "monolss/core/text_fields.h"
#include "tests/apps/cli_support.h"
#include "tests/apps/hostile_world.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;
using testing::RunMonolss;
using testing::ScratchDir;

struct Stopped {
  int exit_code = -1;    // -1 when it ended by a signal it did not handle
  bool was_ready = false;  // the signal came while the run was where the test wanted it
  std::string output;
};

// Runs `monolss ARGS`, sends `signal_number` once `ready()` holds, and waits for the end.
Stopped RunAndStop(const std::string& args, int signal_number, const std::function<bool()>& ready) {
  ScratchDir log;
  const std::string log_path = log.path() + "/output.txt";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::freopen(log_path.c_str(), "w", stdout);
    ::dup2(::fileno(stdout), 2);
    ::execl("/bin/sh", "sh", "-c", ("exec " + std::string(MONOLSS_BINARY) + " " + args).c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  Stopped stopped;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {  // ended before it was ready
      stopped.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      stopped.output = testing::ReadFile(log_path);
      return stopped;
    }
    if (ready()) {
      stopped.was_ready = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, signal_number);
  ::waitpid(pid, &status, 0);
  stopped.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  stopped.output = testing::ReadFile(log_path);
  return stopped;
}

int FilesIn(const std::string& dir, const std::string& extension) {
  int n = 0;
  std::error_code error;
  for (const auto& e : fs::directory_iterator(dir, error)) n += e.path().extension() == extension;
  return n;
}

// The staging directory of a run writing `target`, or "".
std::string StagingOf(const std::string& target) {
  std::error_code error;
  const std::string prefix = fs::path(target).filename().string() + ".incomplete.";
  for (const auto& e : fs::directory_iterator(fs::path(target).parent_path(), error)) {
    if (e.path().filename().string().rfind(prefix, 0) == 0) return e.path().string();
  }
  return "";
}

// Nothing temporary left anywhere below `dir`.
std::string LeftOvers(const std::string& dir) {
  std::string found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".incomplete.") != std::string::npos || name.find(".tmp.") != std::string::npos ||
        name.find(".unchecked.") != std::string::npos || name.find(".replaced.") != std::string::npos) {
      found += e.path().string() + "\n";
    }
  }
  return found;
}

void ExpectStoppedCleanly(const Stopped& s, int signal_number) {
  EXPECT_TRUE(s.was_ready) << "the run ended before the signal:\n" << s.output;
  EXPECT_EQ(s.exit_code, 128 + signal_number) << s.output;
  EXPECT_NE(s.output.find("monolss: stopped by"), std::string::npos) << s.output;
}

TEST(Interrupt, SynthScenesStoppedKeepsTheEarlierRoot) {
  ScratchDir dir;
  const std::string root = dir.path() + "/root";
  ASSERT_EQ(RunMonolss("synth scenes --out " + root + " --frames 3 --seed 1").exit_code, 0);
  const auto before = testing::Snapshot(dir.path());
  const Stopped s = RunAndStop("synth scenes --out " + root + " --frames 400 --seed 2 --threads 2", SIGINT, [&] {
    const std::string staging = StagingOf(root);
    return !staging.empty() && FilesIn(staging + "/training/image_2", ".png") >= 5;
  });
  ExpectStoppedCleanly(s, SIGINT);
  EXPECT_EQ(testing::SnapshotDifference(before, testing::Snapshot(dir.path())), "");
}

TEST(Interrupt, RefineStoppedKeepsTheEarlierSet) {
  ScratchDir dir;
  const std::string root = dir.path() + "/root", pred = dir.path() + "/pred", out = dir.path() + "/out";
  ASSERT_EQ(RunMonolss("synth scenes --out " + root + " --frames 600 --size 320x96 --seed 5").exit_code, 0);
  ASSERT_EQ(RunMonolss("synth predictions --kitti-root " + root + " --split trainval --out " + pred).exit_code, 0);
  ASSERT_EQ(RunMonolss("refine --kitti-root " + root + " --split val --det-dir " + pred + " --out " + out).exit_code, 0);
  const auto before = testing::Snapshot(dir.path());
  const Stopped s = RunAndStop("refine --kitti-root " + root + " --split trainval --det-dir " + pred + " --out " + out +
                                   " --enable overlap --max-iterations 500",
                               SIGTERM, [&] { return !StagingOf(out).empty(); });
  ExpectStoppedCleanly(s, SIGTERM);
  EXPECT_EQ(testing::SnapshotDifference(before, testing::Snapshot(dir.path())), "");
}

// eval writes only at the end: stopped at several moments (before its signal handling starts, too),
// it either finished (a complete new file) or left the earlier one; never a partial or temporary file.
TEST(Interrupt, EvalStoppedAtAnyMomentLeavesAValidJson) {
  MONOLSS_REQUIRE_SHARED();
  ScratchDir dir;
  const std::string kitti = testing::SharedDir() + "/kitti", json = dir.path() + "/r.json";
  const std::string eval = "eval --quiet --threads 1 --kitti-root " + kitti + " --det-dir " + kitti +
                           "/predictions/lidar_car_val/data --json " + json + " --split ";
  ASSERT_EQ(RunMonolss(eval + "val_dev").exit_code, 0);
  const std::string earlier = testing::ReadFile(json);
  int stopped_midway = 0;
  for (const int delay_ms : {0, 30, 60, 100, 150, 200, 300}) {
    const auto start = std::chrono::steady_clock::now();
    const Stopped s = RunAndStop(eval + "val", SIGTERM, [&] {
      return std::chrono::steady_clock::now() - start >= std::chrono::milliseconds(delay_ms);
    });
    const std::string now = testing::ReadFile(json);
    if (s.exit_code == 0) {
      EXPECT_NE(now.find("\"results\""), std::string::npos);
      EXPECT_EQ(now.back(), '\n') << "complete";
      ASSERT_EQ(RunMonolss(eval + "val_dev").exit_code, 0);
    } else {
      EXPECT_TRUE(s.exit_code == 128 + SIGTERM || s.exit_code == -1) << s.exit_code << " " << s.output;
      stopped_midway += s.exit_code == 128 + SIGTERM;
      EXPECT_EQ(now, earlier) << "stopped after " << delay_ms << " ms";
    }
    EXPECT_EQ(LeftOvers(dir.path()), "");
  }
  EXPECT_GT(stopped_midway, 0) << "no run was stopped midway: the test did not test anything";
}

TEST(Interrupt, DetectStoppedKeepsTheEarlierSetAndPictures) {
  MONOLSS_REQUIRE_SHARED();
  ScratchDir dir;
  const std::string weights = testing::SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth";
  const std::string root = dir.path() + "/root", out = dir.path() + "/out", viz = dir.path() + "/viz";
  ASSERT_EQ(RunMonolss("synth scenes --out " + root + " --frames 40 --seed 7").exit_code, 0);
  const std::string detect = "detect --weights " + weights + " --kitti-root " + root + " --threads 2 --out " + out +
                             " --viz " + viz + " --split ";
  ASSERT_EQ(RunMonolss(detect + "val").exit_code, 0);
  const auto before = testing::Snapshot(dir.path());
  const Stopped s = RunAndStop(detect + "trainval", SIGTERM, [&] {
    const std::string staging = StagingOf(out);
    return !staging.empty() && FilesIn(staging, ".txt") >= 2;
  });
  ExpectStoppedCleanly(s, SIGTERM);
  EXPECT_EQ(testing::SnapshotDifference(before, testing::Snapshot(dir.path())), "");
}

TEST(Interrupt, DetectOnAVideoStoppedKeepsTheEarlierResultsAndAnnotatedVideo) {
  MONOLSS_REQUIRE_SHARED();
  ScratchDir dir;
  const std::string weights = testing::SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth";
  const std::string video = dir.path() + "/drive.avi", out = dir.path() + "/out", viz = dir.path() + "/boxes.avi";
  ASSERT_EQ(RunMonolss("synth scenes --out " + dir.path() + "/drive --frames 8 --sequence 8 --size 320x128 --seed 3 --video " +
                       video).exit_code, 0);
  const std::string detect = "detect --weights " + weights + " --video " + video + " --intrinsics 400,400,160,64 --threads 2 "
                             "--out " + out + " --viz " + viz;
  ASSERT_EQ(RunMonolss(detect + " --max-frames 1").exit_code, 0);
  ASSERT_TRUE(fs::exists(viz));
  const auto before = testing::Snapshot(dir.path());
  const Stopped s = RunAndStop(detect, SIGINT, [&] {
    const std::string staging = StagingOf(out);
    return !staging.empty() && FilesIn(staging, ".txt") >= 2;
  });
  ExpectStoppedCleanly(s, SIGINT);
  EXPECT_EQ(testing::SnapshotDifference(before, testing::Snapshot(dir.path())), "");
  EXPECT_EQ(LeftOvers(dir.path()), "");
}

TEST(Interrupt, SubmitStoppedKeepsTheArchiveAndResumesToTheSameBytes) {
  MONOLSS_REQUIRE_SHARED();
  ScratchDir dir;
  const std::string weights = testing::SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth";
  const std::string root = dir.path() + "/root";
  ASSERT_EQ(RunMonolss("synth scenes --out " + root + " --frames 12 --seed 8").exit_code, 0);
  fs::create_directories(root + "/testing");
  for (const char* part : {"image_2", "calib"}) {
    fs::copy(root + "/training/" + part, root + "/testing/" + part, fs::copy_options::recursive);
  }
  fs::copy_file(root + "/ImageSets/trainval.txt", root + "/ImageSets/test.txt");
  const std::string submit = "submit --weights " + weights + " --kitti-root " + root + " --threads 2 --threshold 0.05 --out ";
  ASSERT_EQ(RunMonolss(submit + dir.path() + "/reference.zip").exit_code, 0);
  const std::string zip = dir.path() + "/s.zip", work = zip + ".work";
  const Stopped s = RunAndStop(submit + zip, SIGTERM, [&] { return FilesIn(work, ".txt") >= 2; });
  ExpectStoppedCleanly(s, SIGTERM);
  EXPECT_FALSE(fs::exists(zip));
  EXPECT_EQ(LeftOvers(dir.path()), "");
  ASSERT_LT(FilesIn(work, ".txt"), 12);
  for (const auto& e : fs::directory_iterator(work)) {  // every finished id is a valid result file
    if (e.path().extension() != ".txt") continue;
    EXPECT_TRUE(CheckSubmissionText(ReadTextFile(e.path().string()), e.path().string()).empty()) << e.path();
  }
  const testing::RunResult resumed = RunMonolss(submit + zip + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(testing::ReadFile(zip), testing::ReadFile(dir.path() + "/reference.zip"));
}

TEST(Interrupt, TrainingStoppedSavesACheckpointToResumeFrom) {
  if (!fs::exists(std::string(MONOLSS_BINARY) + "-train")) {
    GTEST_SKIP() << "SKIPPED: this build has no monolss-train (MONOLSS_WITH_TORCH=OFF)";
  }
  ScratchDir dir;
  const std::string root = dir.path() + "/root", out = dir.path() + "/out";
  ASSERT_EQ(RunMonolss("synth scenes --out " + root + " --frames 16 --seed 4").exit_code, 0);
  // Ready a second after training started (its config written, its signal handling in place).
  std::optional<std::chrono::steady_clock::time_point> started;
  const Stopped s = RunAndStop("train --kitti-root " + root + " --train-split train --out " + out +
                                   " --epochs 50 --batch-size 4 --threads 2 --quiet --set model.input_width=256 "
                                   "--set model.input_height=96",
                               SIGTERM, [&] {
                                 if (!started && fs::exists(out + "/config.yaml")) started = std::chrono::steady_clock::now();
                                 return started && std::chrono::steady_clock::now() - *started > std::chrono::seconds(1);
                               });
  EXPECT_TRUE(s.was_ready) << s.output;
  EXPECT_EQ(s.exit_code, 130) << s.output;
  EXPECT_NE(s.output.find("continue with --resume"), std::string::npos) << s.output;
  EXPECT_GT(fs::file_size(out + "/checkpoints/interrupted.pth"), 1000u);
  EXPECT_EQ(LeftOvers(dir.path()), "");
}

}  // namespace
}  // namespace monolss
