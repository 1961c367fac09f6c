// End-to-end tests of `monolss submit`, `submit merge` and `check-submission` with the fixture
// checkpoint: on the six real images (as a testing root) and on a synthetic testing set.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zip.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "monolss/core/kitti_label.h"
#include "tests/apps/cli_support.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;
using testing::RunMonolss;
using testing::RunResult;
using testing::ScratchDir;

const char* const kSix[] = {"000000", "000001", "000002", "000003", "000004", "000005"};

std::string Weights() {
  return testing::SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth";
}

// A testing root (testing/image_2, testing/calib, ImageSets/test.txt) of the six real images.
std::string MakeTestingRoot(const ScratchDir& dir) {
  const std::string kitti = testing::SharedDir() + "/kitti";
  const std::string root = dir.path() + "/root";
  fs::create_directories(root + "/testing/image_2");
  fs::create_directories(root + "/testing/calib");
  std::string ids;
  for (const char* id : kSix) {
    fs::copy_file(kitti + "/training/image_2/" + id + ".png", root + "/testing/image_2/" + id + ".png");
    fs::copy_file(kitti + "/training/calib/" + id + ".txt", root + "/testing/calib/" + id + ".txt");
    ids += std::string(id) + "\n";
  }
  dir.Write("root/ImageSets/test.txt", ids);
  return root;
}

// The options every run here shares: a low threshold, so that the fixture's untrained weights
// give objects (and invalid ones to drop).
std::string SubmitArgs(const std::string& root) {
  return "submit --weights " + Weights() + " --kitti-root " + root + " --threshold 0.05 --threads 2";
}

void Unzip(const std::string& archive, const std::string& dir) {
  int error = 0;
  zip_t* z = zip_open(archive.c_str(), ZIP_RDONLY, &error);
  ASSERT_NE(z, nullptr);
  fs::create_directories(dir);
  for (zip_int64_t i = 0; i < zip_get_num_entries(z, 0); ++i) {
    zip_stat_t st;
    ASSERT_EQ(zip_stat_index(z, i, 0, &st), 0);
    std::string text(st.size, '\0');
    zip_file_t* f = zip_fopen_index(z, i, 0);
    ASSERT_EQ(zip_fread(f, text.data(), st.size), static_cast<zip_int64_t>(st.size));
    zip_fclose(f);
    FILE* out = std::fopen((dir + "/" + st.name).c_str(), "wb");
    std::fwrite(text.data(), 1, text.size(), out);
    std::fclose(out);
  }
  zip_discard(z);
}

// One uninterrupted, unsharded run shared by the tests: the reference archive.
class SubmitCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::SharedDir().empty()) return;
    dir_ = new ScratchDir;
    root_ = MakeTestingRoot(*dir_);
    reference_ = dir_->path() + "/reference.zip";
    const RunResult r = RunMonolss(SubmitArgs(root_) + " --out " + reference_);
    output_ = r.output;
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override { MONOLSS_REQUIRE_SHARED(); }

  static ScratchDir* dir_;
  static std::string root_, reference_, output_;
};
ScratchDir* SubmitCli::dir_ = nullptr;
std::string SubmitCli::root_, SubmitCli::reference_, SubmitCli::output_;

TEST_F(SubmitCli, TheArchiveChecksAndEvaluates) {
  EXPECT_NE(output_.find("6 images"), std::string::npos) << output_;
  EXPECT_NE(output_.find("images/s"), std::string::npos);
  RunResult r = RunMonolss("check-submission " + reference_ + " --split " + root_ + "/ImageSets/test.txt");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Without --split it expects the 7518 testing ids.
  r = RunMonolss("check-submission " + reference_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("7512 expected file(s) missing"), std::string::npos) << r.output;
  // Its contents are KITTI results that `monolss eval` reads (against these frames' labels).
  ScratchDir out;
  Unzip(reference_, out.path() + "/files");
  int objects = 0;
  for (const char* id : kSix) {
    objects += static_cast<int>(
        ReadLabelFile(out.path() + "/files/" + id + ".txt", {LabelFormat::kResult}).size());
  }
  EXPECT_GT(objects, 10);
  r = RunMonolss("eval --gt-dir " + testing::SharedDir() + "/kitti/training/label_2 --split " + root_ +
                 "/ImageSets/test.txt --det-dir " + out.path() + "/files");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(SubmitCli, AKilledRunResumedGivesTheSameBytes) {
  ScratchDir dir;
  const std::string zip = dir.path() + "/killed.zip", work = zip + ".work";
  const std::string command = std::string(MONOLSS_BINARY) + " " + SubmitArgs(root_) + " --out " + zip;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::freopen("/dev/null", "w", stderr);
    ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill it once two of the six files are written.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  auto done = [&] {
    int n = 0;
    if (fs::exists(work)) {
      for (const auto& e : fs::directory_iterator(work)) n += e.path().extension() == ".txt";
    }
    return n;
  };
  while (done() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  EXPECT_FALSE(fs::exists(zip));
  ASSERT_LT(done(), 6);
  // Without --resume a used work directory is refused; with it the run completes.
  RunResult r = RunMonolss(SubmitArgs(root_) + " --out " + zip);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("pass --resume"), std::string::npos) << r.output;
  r = RunMonolss(SubmitArgs(root_) + " --out " + zip + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("already done"), std::string::npos);
  EXPECT_EQ(testing::ReadFile(zip), testing::ReadFile(reference_));
}

TEST_F(SubmitCli, TwoShardsMergedEqualOneRun) {
  ScratchDir dir;
  RunResult r = RunMonolss(SubmitArgs(root_) + " --shard 0/2 --work-dir " + dir.path() + "/p0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The second shard as a Slurm job array task would select it.
  const std::string slurm = "env SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2 " + std::string(MONOLSS_BINARY) +
                            " " + SubmitArgs(root_) + " --work-dir " + dir.path() + "/p1 >/dev/null 2>&1";
  ASSERT_EQ(std::system(slurm.c_str()), 0);
  EXPECT_TRUE(fs::exists(dir.path() + "/p1/000001.txt"));
  EXPECT_FALSE(fs::exists(dir.path() + "/p1/000000.txt"));
  // One part alone does not cover the split.
  r = RunMonolss("submit merge --parts " + dir.path() + "/p0 --kitti-root " + root_ + " --out " + dir.path() + "/m.zip");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("3 missing"), std::string::npos) << r.output;
  r = RunMonolss("submit merge --parts " + dir.path() + "/p0 " + dir.path() + "/p1 --kitti-root " + root_ +
                 " --out " + dir.path() + "/m.zip");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(testing::ReadFile(dir.path() + "/m.zip"), testing::ReadFile(reference_));
}

TEST_F(SubmitCli, MissingInputsAndDuplicateIdsAreNamed) {
  ScratchDir dir;
  const std::string root = MakeTestingRoot(dir);
  fs::remove(root + "/testing/calib/000003.txt");
  RunResult r = RunMonolss(SubmitArgs(root) + " --out " + dir.path() + "/a.zip");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("id 000003: missing calibration"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() + "/a.zip"));
  r = RunMonolss(SubmitArgs(root) + " --out " + dir.path() + "/b.zip --skip-missing");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("skipped (empty file written): id 000003"), std::string::npos) << r.output;
  EXPECT_EQ(fs::file_size(dir.path() + "/b.zip.work/000003.txt"), 0u);
  dir.Write("root/ImageSets/test.txt", "000000\n000001\n000000\n");
  r = RunMonolss(SubmitArgs(root) + " --out " + dir.path() + "/c.zip");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("test.txt:3: field id: '000000' appears twice"), std::string::npos) << r.output;
}

TEST(SubmitCliSynthetic, ASyntheticTestingSetGivesAnArchiveThatChecks) {
  MONOLSS_REQUIRE_SHARED();
  ScratchDir dir;
  const std::string root = dir.path() + "/synth";
  ASSERT_EQ(RunMonolss("synth scenes --out " + root + " --frames 6 --seed 3").exit_code, 0);
  fs::rename(root + "/training", root + "/testing");
  std::string ids;
  for (int i = 0; i < 6; ++i) ids += "00000" + std::to_string(i) + "\n";
  dir.Write("synth/ImageSets/test.txt", ids);
  RunResult r = RunMonolss(SubmitArgs(root) + " --refine --out " + dir.path() + "/s.zip");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunMonolss("check-submission " + dir.path() + "/s.zip --split " + root + "/ImageSets/test.txt");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace
}  // namespace monolss
