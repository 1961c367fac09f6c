// One rule for every command's outputs: no output of a run is, contains or lies inside one of
// its inputs, so that a careless `--out` (the detections' own directory, the KITTI calib folder,
// the checkpoint) can never overwrite what the run reads. Commands declare their inputs and
// outputs; Check() compares them, symlinks resolved, before any work starts, and checks that each
// output can be written: a file output is not a directory, a directory output is not a file, and
// the nearest existing ancestor is a writable directory.
#pragma once

#include <string>
#include <vector>

namespace monolss {

// The absolute path with symlinks of its existing part resolved and no trailing '/': the one
// spelling under which outputs are compared and staged.
std::string ResolvedPath(const std::string& path);

class RunPaths {
 public:
  // `what` names the path in errors ("--det-dir", "the calibrations of --kitti-root"); an empty
  // path is ignored. Paths need not exist yet.
  RunPaths& Input(const std::string& what, const std::string& path);
  RunPaths& OutputFile(const std::string& what, const std::string& path);
  RunPaths& OutputDir(const std::string& what, const std::string& path);

  // Throws monolss::Error naming the output and the input it would overwrite, or why the output
  // cannot be written.
  void Check() const;

 private:
  struct Entry {
    std::string what, path;
    bool is_dir = false;
  };
  std::vector<Entry> inputs_, outputs_;
};

}  // namespace monolss
