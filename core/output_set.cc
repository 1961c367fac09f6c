#include "monolss/core/output_set.h"

#include <signal.h>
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

bool ProcessIsGone(const std::string& pid_text) {
  if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) return false;
  return ::kill(std::stoi(pid_text), 0) != 0 && errno == ESRCH;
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
      if (marker == ".replaced." && !fs::exists(target)) {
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

void OutputSet::Commit() {
  const fs::path target = ResolvedPath(target_);
  try {
    WriteManifest(staging_, command_);
    if (!fs::exists(target)) {
      fs::rename(staging_, target);
    } else if (ForeignFiles(target, command_).empty()) {
      // Only an earlier set of ours: swap the whole directory.
      const std::string replaced = target.string() + ".replaced." + std::to_string(::getpid());
      fs::rename(target, replaced);
      fs::rename(staging_, target);
      fs::remove_all(replaced);
    } else if (overwrite_) {
      for (const std::string& file : FilesBelow(staging_)) {
        if (file == kOutputSetManifest) continue;
        fs::create_directories((target / file).parent_path());
        fs::rename(fs::path(staging_) / file, target / file);
      }
      fs::rename(fs::path(staging_) / kOutputSetManifest, target / kOutputSetManifest);
      fs::remove_all(staging_);
    } else {
      throw Error(what_ + " " + target_ + " received files from another program during the run; nothing was moved");
    }
  } catch (const fs::filesystem_error& e) {
    // The run's work is kept where it is (e.g. a target that is a mount point cannot be swapped).
    committed_ = true;
    UnregisterTemporaryPath(staging_);
    throw Error(what_ + " " + target_ + ": cannot move the finished outputs into place (" + e.code().message() +
                "); they are complete in " + staging_ + " (move them away before the next run into " + target_ + ")");
  }
  committed_ = true;
  UnregisterTemporaryPath(staging_);
}

}  // namespace monolss
