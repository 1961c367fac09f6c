#include "tests/apps/hostile_world.h"

#include <filesystem>
#include <memory>

#include <gtest/gtest.h>

#include "monolss/core/crc32.h"
#include "tests/apps/cli_support.h"

namespace monolss::testing {
namespace fs = std::filesystem;

const HostileWorld& World() {
  static std::unique_ptr<ScratchDir> dir;
  static HostileWorld world;
  if (dir) return world;
  dir = std::make_unique<ScratchDir>();
  world.dir = dir->path();
  world.root = world.dir + "/root";
  world.pred = world.dir + "/pred";
  const RunResult scenes = RunMonolss("synth scenes --out " + world.root + " --frames 8 --size 400x160 --seed 3");
  EXPECT_EQ(scenes.exit_code, 0) << scenes.output;
  const RunResult pred = RunMonolss("synth predictions --kitti-root " + world.root + " --split val --out " + world.pred);
  EXPECT_EQ(pred.exit_code, 0) << pred.output;
  fs::create_directories(world.root + "/testing");
  for (const char* part : {"image_2", "calib"}) {
    fs::copy(world.root + "/training/" + part, world.root + "/testing/" + part, fs::copy_options::recursive);
  }
  dir->Write("root/ImageSets/test.txt", "000003\n000007\n");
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
