#include "tests/apps/hostile_world.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "monolss/core/crc32.h"
#include "tests/apps/cli_support.h"

namespace monolss::testing {
namespace fs = std::filesystem;

namespace {

// The world for the monolss binary as it is now (a rebuilt binary makes its own).
fs::path SharedWorldDir() {
  std::error_code error;
  const auto stamp = fs::last_write_time(MONOLSS_BINARY, error).time_since_epoch().count();
  return fs::path(MONOLSS_BINARY).parent_path() / ("hostile-world-" + std::to_string(static_cast<uint64_t>(stamp)));
}

void MakeWorld(const fs::path& dir) {
  const std::string root = (dir / "root").string(), pred = (dir / "pred").string();
  const RunResult scenes = RunMonolss("synth scenes --out " + root + " --frames 8 --size 400x160 --seed 3");
  ASSERT_EQ(scenes.exit_code, 0) << scenes.output;
  const RunResult predictions = RunMonolss("synth predictions --kitti-root " + root + " --split val --out " + pred);
  ASSERT_EQ(predictions.exit_code, 0) << predictions.output;
  fs::create_directories(root + "/testing");
  for (const char* part : {"image_2", "calib"}) {
    fs::copy(root + "/training/" + part, root + "/testing/" + part, fs::copy_options::recursive);
  }
  fs::create_directories(root + "/ImageSets");
  std::ofstream(root + "/ImageSets/test.txt") << "000003\n000007\n";
}

}  // namespace

// Made once for all the test processes of one binary (every case is its own process) and shared:
// no case may change it, which each case checks. A process makes it in a directory of its own
// and renames that into place; when another process was first, the rename fails and it uses
// that one.
const HostileWorld& World() {
  static HostileWorld world;
  if (!world.dir.empty()) return world;
  const fs::path shared = SharedWorldDir();
  std::error_code error;
  if (!fs::is_directory(shared / "root")) {
    const fs::path mine = shared.string() + ".tmp." + std::to_string(::getpid());
    fs::remove_all(mine, error);
    MakeWorld(mine);
    if (::testing::Test::HasFailure()) return world = {mine.string(), "", "", ""};  // never shared half made
    fs::rename(mine, shared, error);
    if (error) fs::remove_all(mine, error);
    for (const auto& entry : fs::directory_iterator(shared.parent_path(), error)) {  // earlier binaries' worlds
      const std::string name = entry.path().filename().string();
      if (name.rfind("hostile-world-", 0) == 0 && name.find(".tmp.") == std::string::npos && entry.path() != shared) {
        fs::remove_all(entry.path(), error);
      }
    }
  }
  world.dir = shared.string();
  world.root = world.dir + "/root";
  world.pred = world.dir + "/pred";
  if (!SharedDir().empty()) world.weights = SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth";
  return world;
}

std::string HostileCase::CopyRoot() const {
  fs::copy(World().root, Path("root"), fs::copy_options::recursive);
  return Path("root");
}

std::string HostileCase::CopyPred() const {
  fs::copy(World().pred, Path("pred"), fs::copy_options::recursive);
  return Path("pred");
}

void HostileCase::Edit(const std::string& path, const std::string& from, const std::string& to) const {
  std::string text = ReadFile(path);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << path << " has no '" << from << "'";
  text.replace(at, from.size(), to);
  fs::remove(path);  // a new file, not a write through a hard link
  dir_.Write(fs::relative(path, dir_.path()).string(), text);
}

void HostileCase::Succeed(const std::string& args) const {
  const RunResult r = RunMonolss(args);
  ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.output;
}

std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> entries;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(entry.path(), dir).string();
    if (entry.is_symlink()) {
      entries[name] = "link " + fs::read_symlink(entry.path()).string();
    } else if (entry.is_directory()) {
      entries[name] = "directory";
    } else if (!entry.is_regular_file()) {
      entries[name] = "special file";  // a FIFO a case made: opening it would block
    } else {
      const std::string bytes = ReadFile(entry.path().string());
      entries[name] = std::to_string(bytes.size()) + " bytes, crc " + std::to_string(Crc32(bytes));
    }
  }
  return entries;
}

std::string SnapshotDifference(const std::map<std::string, std::string>& before,
                               const std::map<std::string, std::string>& after) {
  std::string difference;
  for (const auto& [name, what] : before) {
    const auto it = after.find(name);
    if (it == after.end()) difference += "gone " + name + "\n";
    else if (it->second != what) difference += "changed " + name + "\n";
  }
  for (const auto& [name, what] : after) {
    if (!before.count(name)) difference += "new " + name + "\n";
  }
  return difference;
}

}  // namespace monolss::testing
