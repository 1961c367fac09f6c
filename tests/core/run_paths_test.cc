// The one rule for outputs: an output that is, contains or lies inside an input is refused,
// naming both, symlinks and relative spellings included.
#include "monolss/core/run_paths.h"

#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

std::string Refusal(const RunPaths& paths) {
  try {
    paths.Check();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(RunPaths, OutputsThatAreContainOrLieInsideAnInputAreRefused) {
  testing::ScratchDir dir;
  const std::string det = dir.path() + "/det", out = dir.path() + "/refined";
  std::filesystem::create_directories(det);
  EXPECT_EQ(Refusal(RunPaths().Input("--det-dir", det).OutputDir("--out", out)), "");
  EXPECT_EQ(Refusal(RunPaths().Input("--det-dir", det).OutputDir("--out", dir.path() + "/det2")), "");  // a sibling
  EXPECT_EQ(Refusal(RunPaths().Input("--det-dir", "").OutputDir("--out", det)), "");  // no input given
  const std::string same = Refusal(RunPaths().Input("--det-dir", det).OutputDir("--out", det + "/"));
  EXPECT_NE(same.find("--out " + det + "/ is the input --det-dir " + det), std::string::npos) << same;
  EXPECT_NE(Refusal(RunPaths().Input("--det-dir", det).OutputFile("--json", det + "/r.json")).find("lies inside"),
            std::string::npos);
  EXPECT_NE(Refusal(RunPaths().Input("--weights", det + "/w.pth").OutputDir("--out", dir.path())).find("contains"),
            std::string::npos);
  // Other spellings of the same place.
  EXPECT_NE(Refusal(RunPaths().Input("--det-dir", det).OutputDir("--out", dir.path() + "/x/../det")), "");
  std::filesystem::create_directory_symlink(det, dir.path() + "/link");
  EXPECT_NE(Refusal(RunPaths().Input("--det-dir", det).OutputDir("--out", dir.path() + "/link")), "");
  const std::filesystem::path before = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  const std::string relative = Refusal(RunPaths().Input("--det-dir", det).OutputDir("--out", "det"));
  std::filesystem::current_path(before);
  EXPECT_NE(relative, "");
}

TEST(RunPaths, OutputsThatCannotBeWrittenAreRefusedBeforeAnyWork) {
  testing::ScratchDir dir;
  const std::string file = dir.path() + "/results.json", sub = dir.path() + "/sub";
  std::filesystem::create_directories(sub);
  dir.Write("results.json", "{}");
  EXPECT_EQ(Refusal(RunPaths().OutputFile("--json", file)), "");  // replaced later, atomically
  EXPECT_EQ(Refusal(RunPaths().OutputFile("--json", dir.path() + "/new/deeper/r.json")), "");
  EXPECT_NE(Refusal(RunPaths().OutputFile("--json", sub)).find("--json " + sub + " is a directory"), std::string::npos);
  EXPECT_NE(Refusal(RunPaths().OutputFile("--json", dir.path() + "/x/")).find("ends in '/'"), std::string::npos);
  EXPECT_NE(Refusal(RunPaths().OutputDir("--out", file)).find("--out " + file + " is a file"), std::string::npos);
  EXPECT_NE(Refusal(RunPaths().OutputDir("--out", file + "/below")).find("is a file, not a directory"),
            std::string::npos);
  EXPECT_NE(Refusal(RunPaths().OutputDir("--out", sub).OutputDir("--viz", sub + "/viz")).find("overlap"),
            std::string::npos);
  // A link to nothing would be found only when the run's outputs are moved into place.
  std::filesystem::create_symlink(dir.path() + "/gone", dir.path() + "/dangling");
  EXPECT_NE(Refusal(RunPaths().OutputDir("--out", dir.path() + "/dangling"))
                .find("is a symlink to " + dir.path() + "/gone, which does not exist"),
            std::string::npos);
  EXPECT_NE(Refusal(RunPaths().OutputFile("--json", dir.path() + "/a\tb.json")).find("'a\\x09b.json' holds a control character"),
            std::string::npos);
  if (::geteuid() != 0) {  // root writes anywhere
    std::filesystem::permissions(sub, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    EXPECT_NE(Refusal(RunPaths().OutputDir("--out", sub + "/new")).find("cannot write in"), std::string::npos);
    std::filesystem::permissions(sub, std::filesystem::perms::owner_all);
  }
}

}  // namespace
}  // namespace monolss
