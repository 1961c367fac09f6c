#include "monolss/core/output_set.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "monolss/core/error.h"
#include "monolss/core/interrupt_cleanup.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/text_fields.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;

// Regular files below `dir`, as paths relative to it.
std::vector<std::string> FilesBelow(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_directory()) files.push_back(fs::relative(entry.path(), dir).string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Files of the target that no earlier run of `command` listed in its manifest.
std::vector<std::string> ForeignFiles(const fs::path& target, const std::string& command) {
  std::set<std::string> ours;
  std::ifstream manifest(target / kOutputSetManifest);
  std::string line;
  if (std::getline(manifest, line) && line == "monolss " + command) {
    while (std::getline(manifest, line)) ours.insert(line);
  }
  std::vector<std::string> foreign;
  for (const std::string& file : FilesBelow(target)) {
    if (file != kOutputSetManifest && !ours.count(file)) foreign.push_back(file);
  }
  return foreign;
}

// Inside a staging directory while its set is merged into a target holding foreign files: the
// target's files that the merge replaced, kept until the merge is complete.
constexpr const char* kReplacedDir = ".monolss-replaced";

// Why target/file cannot be written: an entry of the wrong kind, or a link, on its way there.
std::string MoveConflict(const fs::path& target, const std::string& file) {
  fs::path at = target;
  const fs::path relative(file);
  for (auto part = relative.begin(); part != relative.end(); ++part) {
    at /= *part;
    const bool last = std::next(part) == relative.end();
    std::error_code error;
    const fs::file_status status = fs::symlink_status(at, error);
    if (!fs::exists(status)) return "";
    if (last) return fs::is_directory(status) ? at.string() + " is a directory" : "";
    if (fs::is_symlink(status)) return at.string() + " is a symlink (the file would be written where it points)";
    if (!fs::is_directory(status)) return at.string() + " is a file, not a directory";
  }
  return "";
}

// Undoes a merge that stopped part way: the set's files that had reached the target go back into
// staging, and the target's files that they replaced go back where they were.
void RollBackMerge(const fs::path& staging, const fs::path& target, const std::vector<std::string>& files) {
  std::error_code error;
  for (const std::string& file : files) {
    if (!fs::exists(fs::symlink_status(staging / file, error))) fs::rename(target / file, staging / file, error);
  }
  const fs::path replaced = staging / kReplacedDir;
  if (fs::is_directory(replaced, error)) {
    for (const std::string& file : FilesBelow(replaced)) fs::rename(replaced / file, target / file, error);
  }
  fs::remove_all(replaced, error);
}

// Moves each file of the set into a target holding foreign files, the manifest last; all or
// nothing: on failure everything is rolled back and the error rethrown. The caller has checked
// each move with MoveConflict.
void MergeInto(const fs::path& staging, const fs::path& target) {
  std::vector<std::string> files = FilesBelow(staging);
  files.erase(std::remove(files.begin(), files.end(), kOutputSetManifest), files.end());
  files.push_back(kOutputSetManifest);
  const fs::path replaced = staging / kReplacedDir;
  try {
    for (const std::string& file : files) {
      const fs::path to = target / file;
      if (fs::exists(fs::symlink_status(to))) {
        fs::create_directories((replaced / file).parent_path());
        fs::rename(to, replaced / file);
      }
      fs::create_directories(to.parent_path());
      fs::rename(staging / file, to);
    }
  } catch (const fs::filesystem_error&) {
    RollBackMerge(staging, target, files);
    throw;
  }
  fs::remove_all(staging);
}

// A killed run's staging directory: a merge it had begun is rolled back first (its manifest,
// moved last, is still there), then the directory goes.
void RemoveDeadStaging(const fs::path& staging, const fs::path& target) {
  std::error_code error;
  if (fs::is_directory(staging / kReplacedDir, error) && fs::exists(staging / kOutputSetManifest, error)) {
    std::vector<std::string> files;
    std::ifstream manifest(staging / kOutputSetManifest);
    std::string line;
    std::getline(manifest, line);  // "monolss COMMAND"
    while (std::getline(manifest, line)) files.push_back(line);
    RollBackMerge(staging, target, files);
  }
  fs::remove_all(staging, error);
}

// Staging directories of runs that were killed; an earlier set a killed run had moved aside
// while committing is put back.
void CleanUpAfterDeadRuns(const fs::path& target) {
  std::error_code error;
  const fs::path parent = target.parent_path();
  const std::string name = target.filename().string();
  for (const auto& entry : fs::directory_iterator(parent, error)) {
    const std::string entry_name = entry.path().filename().string();
    for (const std::string marker : {".incomplete.", ".replaced."}) {
      const std::string prefix = name + marker;
      if (entry_name.rfind(prefix, 0) != 0 || !ProcessIsGone(entry_name.substr(prefix.size()))) continue;
      if (marker == ".incomplete.") {
        RemoveDeadStaging(entry.path(), target);
      } else if (!fs::exists(target)) {
        fs::rename(entry.path(), target, error);
      } else {
        fs::remove_all(entry.path(), error);
      }
    }
  }
}

void WriteManifest(const fs::path& dir, const std::string& command) {
  std::ostringstream text;
  text << "monolss " << command << "\n";
  for (const std::string& file : FilesBelow(dir)) {
    if (HasControlCharacter(file)) {
      throw Error(dir.string() + ": cannot list the output " + EscapedName(file) + " (a control character in its name)");
    }
    if (file != kOutputSetManifest) text << file << "\n";
  }
  std::ofstream out(dir / kOutputSetManifest, std::ios::trunc);
  out << text.str();
  if (!out.flush()) throw Error((dir / kOutputSetManifest).string() + ": cannot write");
}

}  // namespace

OutputSet::OutputSet(std::string what, std::string target, std::string command, bool overwrite)
    : what_(std::move(what)), target_(std::move(target)), command_(std::move(command)), overwrite_(overwrite) {
  // Symlinks resolved: a target that links to a directory elsewhere is replaced there, the link kept.
  const fs::path absolute = ResolvedPath(target_);
  std::error_code error;
  if (fs::exists(absolute, error) && !fs::is_directory(absolute, error)) {
    throw Error(what_ + " " + target_ + " is a file; give a directory");
  }
  fs::create_directories(absolute.parent_path(), error);
  if (error) throw Error(what_ + " " + target_ + ": cannot create its parent (" + error.message() + ")");
  CleanUpAfterDeadRuns(absolute);
  if (fs::is_directory(absolute) && !overwrite_) {
    const std::vector<std::string> foreign = ForeignFiles(absolute, command_);
    if (!foreign.empty()) {
      throw Error(what_ + " " + target_ + " already holds " + std::to_string(foreign.size()) +
                  " file(s) that monolss " + command_ + " did not write (e.g. " + foreign.front() +
                  "); choose an empty or new directory, or pass --overwrite to write beside them");
    }
  }
  staging_ = absolute.string() + ".incomplete." + std::to_string(::getpid());
  fs::remove_all(staging_, error);
  if (!CreateTemporaryPath(staging_, [&] { return fs::create_directory(staging_, error) && !error; })) {
    throw Error(what_ + " " + target_ + ": cannot write beside it (" + error.message() + ")");
  }
}

OutputSet::~OutputSet() {
  if (committed_) return;
  std::error_code error;
  fs::remove_all(staging_, error);
  UnregisterTemporaryPath(staging_);
}

void OutputSet::CheckNames(const std::vector<std::string>& files) const {
  const fs::path target = ResolvedPath(target_);
  if (!fs::is_directory(target) || ForeignFiles(target, command_).empty()) return;  // replaced whole
  for (const std::string& file : files) {
    if (const std::string conflict = MoveConflict(target, file); !conflict.empty()) {
      throw Error(what_ + " " + target_ + ": cannot write " + file + " there: " + conflict +
                  "; nothing was written (remove it, or choose another directory)");
    }
  }
}

void OutputSet::Commit() {
  const fs::path target = ResolvedPath(target_);
  // On failure the run's work is kept where it is (a target that is a mount point cannot be swapped).
  const auto keep_staged = [&](const std::string& reason) {
    committed_ = true;
    UnregisterTemporaryPath(staging_);
    return Error(what_ + " " + target_ + ": cannot move the finished outputs into place (" + reason + "); " +
                 target_ + " is as it was, and the new outputs are complete in " + staging_ +
                 " (move them away before the next run into " + target_ + ")");
  };
  try {
    WriteManifest(staging_, command_);
    if (!fs::exists(target)) {
      fs::rename(staging_, target);
    } else if (ForeignFiles(target, command_).empty()) {
      // Only an earlier set of ours: swap the whole directory.
      const std::string replaced = target.string() + ".replaced." + std::to_string(::getpid());
      fs::rename(target, replaced);
      try {
        fs::rename(staging_, target);
      } catch (const fs::filesystem_error&) {
        std::error_code ignored;
        fs::rename(replaced, target, ignored);
        throw;
      }
      fs::remove_all(replaced);
    } else if (overwrite_) {
      for (const std::string& file : FilesBelow(staging_)) {
        if (const std::string conflict = MoveConflict(target, file); !conflict.empty()) throw keep_staged(conflict);
      }
      MergeInto(staging_, target);
    } else {
      throw keep_staged("files from another program appeared there during the run");
    }
  } catch (const fs::filesystem_error& e) {
    throw keep_staged(e.code().message());
  }
  committed_ = true;
  UnregisterTemporaryPath(staging_);
}

}  // namespace monolss
