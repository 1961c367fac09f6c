// A directory of outputs that appears complete or not at all. The run writes into a staging
// directory beside the target (TARGET.incomplete.PID); Commit() moves the finished set into place,
// replacing the set an earlier run of the same command wrote there. A run that fails or is
// stopped leaves the target exactly as it was.
//
// Each committed set lists its files in TARGET/.monolss-set ("monolss COMMAND" then one relative
// path per line). A target holding files that no earlier run of the command wrote (a KITTI root,
// someone's results) is refused unless `overwrite` is set; then the new files are moved in beside
// them, replacing files of the same name, and nothing else is touched.
#pragma once

#include <string>
#include <vector>

namespace monolss {

inline constexpr const char* kOutputSetManifest = ".monolss-set";

class OutputSet {
 public:
  // `what` names the target in errors ("--out"); `command` is the writing command ("detect").
  // Throws Error when the target is a file, holds foreign files without `overwrite`, or the
  // staging directory cannot be created. Removes stale staging directories of dead runs.
  OutputSet(std::string what, std::string target, std::string command, bool overwrite);
  ~OutputSet();  // without Commit(): removes the staging directory and what it holds
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Where the run writes its set.
  const std::string& path() const { return staging_; }

  // Throws Error, before any work, when one of these files (paths relative to the set) could not
  // be moved into the target when it holds foreign files: a directory or a file in the way.
  void CheckNames(const std::vector<std::string>& files) const;

  // Moves the set into the target: a new target or an earlier set of ours is swapped whole; a
  // target with foreign files (--overwrite) receives the files one by one, all or nothing, a
  // killed merge rolled back by the next run. When that fails (a target that is a mount point, a
  // directory in a file's place) it throws Error, leaving the target as it was and the complete
  // set in the staging directory, and saying so.
  void Commit();

 private:
  std::string what_, target_, command_, staging_;
  bool overwrite_ = false, committed_ = false;
};

}  // namespace monolss
