// The one rule for outputs: an output that is, contains or lies inside an input is refused,
// naming both, symlinks and relative spellings included.
#include "core/run_paths.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "core/error.h"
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
  EXPECT_EQ(Refusal(RunPaths().Input("--det-dir", det).Output("--out", out)), "");
  EXPECT_EQ(Refusal(RunPaths().Input("--det-dir", det).Output("--out", dir.path() + "/det2")), "");  // a sibling
  EXPECT_EQ(Refusal(RunPaths().Input("--det-dir", "").Output("--out", det)), "");  // no input given
  const std::string same = Refusal(RunPaths().Input("--det-dir", det).Output("--out", det + "/"));
  EXPECT_NE(same.find("--out " + det + "/ is the input --det-dir " + det), std::string::npos) << same;
  EXPECT_NE(Refusal(RunPaths().Input("--det-dir", det).Output("--json", det + "/r.json")).find("lies inside"),
            std::string::npos);
  EXPECT_NE(Refusal(RunPaths().Input("--weights", det + "/w.pth").Output("--out", dir.path())).find("contains"),
            std::string::npos);
  // Other spellings of the same place.
  EXPECT_NE(Refusal(RunPaths().Input("--det-dir", det).Output("--out", dir.path() + "/x/../det")), "");
  std::filesystem::create_directory_symlink(det, dir.path() + "/link");
  EXPECT_NE(Refusal(RunPaths().Input("--det-dir", det).Output("--out", dir.path() + "/link")), "");
  const std::filesystem::path before = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  const std::string relative = Refusal(RunPaths().Input("--det-dir", det).Output("--out", "det"));
  std::filesystem::current_path(before);
  EXPECT_NE(relative, "");
}

}  // namespace
}  // namespace monolss
