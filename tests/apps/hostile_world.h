// The data the hostile-input tests damage: a small synthetic KITTI root (training and testing
// parts), detector-like predictions with sidecars, and helpers that copy and damage them inside
// a case's own directory, and a snapshot of every file, to prove that nothing changed.
#pragma once

#include <map>
#include <string>

#include "tests/core/test_support.h"

namespace monolss::testing {

struct HostileWorld {
  std::string dir;   // everything below is inside
  std::string root;  // KITTI root: training/{image_2,label_2,calib,image_sizes.txt}, testing/, ImageSets
  std::string pred;  // predictions for the split val (000003, 000007) with sidecars
  std::string weights;  // the fixture checkpoint in ../shared, "" without it
};

// Built once per monolss binary, beside it, and shared by the test processes (synth scenes and
// predictions of that binary); read-only.
const HostileWorld& World();

// One case's directory, with copies of the world to damage.
class HostileCase {
 public:
  const ScratchDir& dir() const { return dir_; }
  const HostileWorld& world() const { return World(); }
  std::string Path(const std::string& relative) const { return dir_.path() + "/" + relative; }
  std::string Write(const std::string& relative, const std::string& contents) const {
    return dir_.Write(relative, contents);
  }
  std::string CopyRoot() const;  // DIR/root, a full copy
  std::string CopyPred() const;  // DIR/pred
  // Replaces the first `from` in the file by `to` (the test fails when `from` is absent).
  void Edit(const std::string& path, const std::string& from, const std::string& to) const;
  // Runs monolss ARGS, which must succeed (an earlier good result).
  void Succeed(const std::string& args) const;

 private:
  ScratchDir dir_;
};

// Every file and link below the directories: relative path -> size, CRC-32 (or link target).
std::map<std::string, std::string> Snapshot(const std::string& dir);
// The entries that differ, one per line ("changed X", "new X", "gone X"); "" when none.
std::string SnapshotDifference(const std::map<std::string, std::string>& before,
                               const std::map<std::string, std::string>& after);

}  // namespace monolss::testing
