// Output sets: written beside the target and moved into place only when complete; foreign files
// refused without --overwrite and never touched with it; dead runs' leftovers cleaned up.
#include "monolss/core/output_set.h"

#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "monolss/core/interrupt_cleanup.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;

std::string Refusal(const std::string& target, const std::string& command, bool overwrite) {
  try {
    OutputSet set("--out", target, command, overwrite);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(OutputSet, AppearsOnlyWhenCommittedAndReplacesItsOwnEarlierSet) {
  testing::ScratchDir dir;
  const std::string target = dir.path() + "/out";
  {
    OutputSet set("--out", target, "detect", false);
    std::FILE* f = std::fopen((set.path() + "/000001.txt").c_str(), "w");
    std::fputs("first\n", f);
    std::fclose(f);
    EXPECT_FALSE(fs::exists(target)) << "nothing appears before the commit";
    set.Commit();
  }
  EXPECT_EQ(testing::ReadFile(target + "/000001.txt"), "first\n");
  EXPECT_EQ(testing::ReadFile(target + "/" + kOutputSetManifest), "monolss detect\n000001.txt\n");
  {  // A failed rerun leaves the earlier set as it was and no staging directory.
    OutputSet set("--out", target, "detect", false);
    fs::create_directories(set.path() + "/sub");
    std::FILE* f = std::fopen((set.path() + "/sub/000002.txt").c_str(), "w");
    std::fclose(f);
  }
  EXPECT_EQ(testing::ReadFile(target + "/000001.txt"), "first\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
  {  // A complete rerun replaces the whole earlier set: stale files do not survive.
    OutputSet set("--out", target + "/", "detect", false);
    std::FILE* f = std::fopen((set.path() + "/000002.txt").c_str(), "w");
    std::fclose(f);
    set.Commit();
  }
  EXPECT_FALSE(fs::exists(target + "/000001.txt"));
  EXPECT_TRUE(fs::exists(target + "/000002.txt"));
  EXPECT_NE(Refusal(target, "refine", false).find("monolss refine did not write"), std::string::npos)
      << "another command's set is foreign";
}

TEST(OutputSet, ForeignFilesAreRefusedWithoutOverwriteAndKeptWithIt) {
  testing::ScratchDir dir;
  dir.Write("root/training/label_2/000001.txt", "Car ...\n");
  const std::string target = dir.path() + "/root";
  const std::string refusal = Refusal(target, "synth scenes", false);
  EXPECT_NE(refusal.find("--out " + target + " already holds 1 file(s) that monolss synth scenes did not write "
                         "(e.g. training/label_2/000001.txt)"),
            std::string::npos)
      << refusal;
  EXPECT_NE(refusal.find("--overwrite"), std::string::npos);
  {
    OutputSet set("--out", target, "synth scenes", true);
    fs::create_directories(set.path() + "/training/calib");
    std::FILE* f = std::fopen((set.path() + "/training/calib/000001.txt").c_str(), "w");
    std::fclose(f);
    set.Commit();
  }
  EXPECT_EQ(testing::ReadFile(target + "/training/label_2/000001.txt"), "Car ...\n");
  EXPECT_TRUE(fs::exists(target + "/training/calib/000001.txt"));
  EXPECT_EQ(Refusal(target + "/training/label_2/000001.txt", "x", false),
            "--out " + target + "/training/label_2/000001.txt is a file; give a directory");
  EXPECT_EQ(Refusal(dir.path() + "/empty", "detect", false), "");
}

TEST(OutputSet, LeftoversOfKilledRunsAreCleanedUpAndAMovedAsideSetIsRestored) {
  testing::ScratchDir dir;
  const std::string target = dir.path() + "/out";
  const std::string dead = "999999999";  // beyond pid_max: never a live process
  dir.Write("out.incomplete." + dead + "/000001.txt", "partial\n");
  dir.Write("out.replaced." + dead + "/000001.txt", "earlier\n");
  dir.Write("out.replaced." + dead + "/" + kOutputSetManifest, "monolss detect\n000001.txt\n");
  { OutputSet set("--out", target, "detect", false); }
  EXPECT_FALSE(fs::exists(target + ".incomplete." + dead));
  EXPECT_EQ(testing::ReadFile(target + "/000001.txt"), "earlier\n");
}

// Writes a file into a staging directory.
void Stage(const OutputSet& set, const std::string& name, const std::string& text) {
  fs::create_directories(fs::path(set.path() + "/" + name).parent_path());
  std::FILE* f = std::fopen((set.path() + "/" + name).c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
}

TEST(OutputSet, AnOverwriteMergeIsAllOrNothing) {
  testing::ScratchDir dir;
  const std::string target = dir.path() + "/out";
  dir.Write("out/notes.txt", "mine\n");
  dir.Write("out/000001.txt", "old\n");
  dir.Write("out/000002.txt/inside", "a foreign directory named like a result\n");
  OutputSet set("--out", target, "detect", true);
  // Known names are checked before any work.
  EXPECT_NO_THROW(set.CheckNames({"000001.txt", "000003.txt"}));
  const std::string refusal = testing::ErrorMessageOf([&] { set.CheckNames({"000001.txt", "000002.txt"}); });
  EXPECT_NE(refusal.find("cannot write 000002.txt there: " + target + "/000002.txt is a directory"), std::string::npos)
      << refusal;
  // Found only at the commit: nothing in the target moves, and the new set stays whole in staging.
  Stage(set, "000001.txt", "new\n");
  Stage(set, "000002.txt", "new\n");
  const std::string staging = set.path();
  const std::string failure = testing::ErrorMessageOf([&] { set.Commit(); });
  EXPECT_NE(failure.find(target + " is as it was, and the new outputs are complete in " + staging), std::string::npos)
      << failure;
  EXPECT_EQ(testing::ReadFile(target + "/000001.txt"), "old\n");
  EXPECT_EQ(testing::ReadFile(staging + "/000002.txt"), "new\n");
  EXPECT_FALSE(fs::exists(target + "/" + kOutputSetManifest));
  fs::remove_all(staging);
  // Without the conflict the merge replaces the same names and keeps the rest.
  fs::remove_all(target + "/000002.txt");
  {
    OutputSet again("--out", target, "detect", true);
    Stage(again, "000001.txt", "new\n");
    again.Commit();
  }
  EXPECT_EQ(testing::ReadFile(target + "/000001.txt"), "new\n");
  EXPECT_EQ(testing::ReadFile(target + "/notes.txt"), "mine\n");
}

TEST(OutputSet, AMergeKilledHalfWayIsRolledBackByTheNextRun) {
  testing::ScratchDir dir;
  const std::string target = dir.path() + "/out";
  const std::string dead = "999999999";
  dir.Write("out/notes.txt", "mine\n");
  // As a killed merge leaves it: 000001.txt moved in over the user's file (kept aside), 000002.txt
  // not yet moved, the manifest still in staging.
  dir.Write("out/000001.txt", "new\n");
  dir.Write("out.incomplete." + dead + "/.monolss-replaced/000001.txt", "theirs\n");
  dir.Write("out.incomplete." + dead + "/000002.txt", "new\n");
  dir.Write("out.incomplete." + dead + "/" + kOutputSetManifest, "monolss detect\n000001.txt\n000002.txt\n");
  { OutputSet set("--out", target, "detect", true); }
  EXPECT_EQ(testing::ReadFile(target + "/000001.txt"), "theirs\n");
  EXPECT_FALSE(fs::exists(target + "/000002.txt"));
  EXPECT_EQ(testing::ReadFile(target + "/notes.txt"), "mine\n");
  EXPECT_FALSE(fs::exists(target + ".incomplete." + dead));
}

TEST(OutputSet, AControlCharacterInAnOutputNameIsRefusedNotListed) {
  testing::ScratchDir dir;
  OutputSet set("--out", dir.path() + "/out", "detect", false);
  Stage(set, "a\nb.txt", "x\n");
  EXPECT_NE(testing::ErrorMessageOf([&] { set.Commit(); }).find("'a\\x0ab.txt' (a control character in its name)"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir.path() + "/out"));
}

TEST(OutputSet, ATargetThatIsALinkIsReplacedWhereItPointsAndTheLinkKept) {
  testing::ScratchDir dir;
  fs::create_directories(dir.path() + "/disk/out");
  fs::create_directory_symlink(dir.path() + "/disk/out", dir.path() + "/out");
  {
    OutputSet set("--out", dir.path() + "/out", "detect", false);
    std::FILE* f = std::fopen((set.path() + "/a.txt").c_str(), "w");
    std::fclose(f);
    set.Commit();
  }
  EXPECT_TRUE(fs::is_symlink(dir.path() + "/out"));
  EXPECT_TRUE(fs::exists(dir.path() + "/disk/out/a.txt"));
}

TEST(OutputSet, InterruptCleanupRemovesTheStagingDirectory) {
  testing::ScratchDir dir;
  OutputSet set("--out", dir.path() + "/out", "detect", false);
  dir.Write("out.incomplete.x", "");  // an unrelated name that only looks alike
  std::FILE* f = std::fopen((set.path() + "/a.txt").c_str(), "w");
  std::fclose(f);
  // In a child, as in a stopped program: RemoveTemporaryPaths() is its last act before the exit.
  EXPECT_EXIT(
      {
        RemoveTemporaryPaths();
        std::_Exit(0);
      },
      ::testing::ExitedWithCode(0), "");
  EXPECT_FALSE(fs::exists(set.path()));
  EXPECT_TRUE(fs::exists(dir.path() + "/out.incomplete.x"));
}

}  // namespace
}  // namespace monolss
