// Single-file outputs: what may be replaced without --overwrite, and the temporaries that killed
// runs leave beside them.
#include "monolss/core/output_file.h"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "monolss/core/atomic_file.h"
#include "monolss/core/text_fields.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;

// The id of a process that has ended (and been reaped).
std::string DeadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return std::to_string(child);
}

TEST(CheckReplaceable, OnlyAnEarlierOutputOfTheSameKindIsReplacedWithoutOverwrite) {
  testing::ScratchDir dir;
  const std::string avi = dir.Write("v.avi", std::string("RIFF\x10\0\0\0AVI LIST", 16));
  const std::string mine = dir.Write("m.mp4", "my notes, not a video\n");
  const std::string png = dir.Write("p.png", std::string("\x89PNG\r\n\x1a\n", 8) + "rest");
  EXPECT_NO_THROW(CheckReplaceable("--viz", avi, IsVideoFile, false));
  EXPECT_NO_THROW(CheckReplaceable("--plot", png, IsPicture, false));
  EXPECT_NO_THROW(CheckReplaceable("--viz", dir.path() + "/new.mp4", IsVideoFile, false));
  const std::string refusal = testing::ErrorMessageOf([&] { CheckReplaceable("--viz", mine, IsVideoFile, false); });
  EXPECT_NE(refusal.find("--viz " + mine + ": the file there is not an earlier output of this kind"), std::string::npos)
      << refusal;
  EXPECT_NE(testing::ErrorMessageOf([&] { CheckReplaceable("--plot", avi, IsPicture, false); }).find("--overwrite"),
            std::string::npos);
  EXPECT_NO_THROW(CheckReplaceable("--viz", mine, IsVideoFile, true));
  EXPECT_EQ(testing::ReadFile(mine), "my notes, not a video\n") << "checking never changes the file";
  EXPECT_TRUE(IsVideoFile(std::string("\0\0\0\x18" "ftypisom", 12)));
  EXPECT_TRUE(IsVideoFile("\x1a\x45\xdf\xa3 matroska"));
  EXPECT_TRUE(IsPicture("\xff\xd8\xff\xe0 jpeg"));
  EXPECT_TRUE(IsZipArchive("PK\x03\x04..."));
  EXPECT_FALSE(IsJsonOfSchema("{\"schema\": \"monolss.eval/1\"}", "monolss.refine_eval/1"));
}

TEST(Temporaries, KilledRunsLeftoversGoAndLiveOnesStay) {
  testing::ScratchDir dir;
  const std::string target = dir.path() + "/v.avi";
  const std::string mine = TemporarySibling(target);
  EXPECT_EQ(fs::path(mine).filename().string().rfind("v.tmp." + std::to_string(::getpid()) + ".", 0), 0u) << mine;
  EXPECT_EQ(fs::path(mine).extension(), ".avi") << "writers choose the container by the extension";
  const std::string dead = DeadPid();
  dir.Write("v.tmp." + dead + ".0.avi", "killed run's video");
  dir.Write("v.tmp." + dead + ".3.avi.Ab12Cd", "a library's own temporary of it");
  dir.Write(fs::path(mine).filename().string(), "a live run's video");
  dir.Write("v.tmp.notapid.avi", "someone's file");
  dir.Write("w.tmp." + dead + ".0.avi", "another output's");
  fs::create_directories(dir.path() + "/v.tmp." + dead + ".9");  // directories are never removed here
  CheckReplaceable("--viz", target, IsVideoFile, false);
  EXPECT_FALSE(fs::exists(dir.path() + "/v.tmp." + dead + ".0.avi"));
  EXPECT_FALSE(fs::exists(dir.path() + "/v.tmp." + dead + ".3.avi.Ab12Cd"));
  EXPECT_TRUE(fs::exists(mine));
  EXPECT_TRUE(fs::exists(dir.path() + "/v.tmp.notapid.avi"));
  EXPECT_TRUE(fs::exists(dir.path() + "/w.tmp." + dead + ".0.avi"));
  EXPECT_TRUE(fs::is_directory(dir.path() + "/v.tmp." + dead + ".9"));
}

TEST(ControlCharacters, AreFoundAndEscapedForMessages) {
  EXPECT_FALSE(HasControlCharacter("000001 é.png"));
  EXPECT_TRUE(HasControlCharacter("a\nb"));
  EXPECT_TRUE(HasControlCharacter(std::string("a\x7f", 2)));
  EXPECT_EQ(EscapedName("a\nb\x1b"), "'a\\x0ab\\x1b'");
}

}  // namespace
}  // namespace monolss
