// Temporary paths of a run in progress (staging directories, files not yet renamed into place)
// that must not outlive a process stopped by a signal. The library registers them while it uses
// them; a program that handles SIGINT/SIGTERM calls RemoveTemporaryPaths() before it exits.
// The library itself never installs signal handlers.
#pragma once

#include <functional>
#include <string>

namespace monolss {

// Registers `path`, then runs `create` (which makes it) under the same lock, so that a stop can
// never fall between a path appearing and it being known. `create` returns false when it failed;
// the path is then unregistered again and false returned.
bool CreateTemporaryPath(const std::string& path, const std::function<bool()>& create);
void RegisterTemporaryPath(const std::string& path);
void UnregisterTemporaryPath(const std::string& path);

// Removes every registered path (files and whole directories); safe to call from any thread,
// not from a signal handler. It is for a process about to exit: afterwards, registering and
// creating block, so that no other thread can make a new temporary path before the exit.
void RemoveTemporaryPaths();

// Whether `pid_text` (the digits a run put into a temporary name) names a process that no longer
// exists: a run killed before it could clean up.
bool ProcessIsGone(const std::string& pid_text);

}  // namespace monolss
