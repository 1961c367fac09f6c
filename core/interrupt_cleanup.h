// Temporary paths of a run in progress (staging directories, files not yet renamed into place)
// that must not outlive a process stopped by a signal. The library registers them while it uses
// them; a program that handles SIGINT/SIGTERM calls RemoveTemporaryPaths() before it exits.
// The library itself never installs signal handlers.
#pragma once

#include <string>

namespace monolss {

void RegisterTemporaryPath(const std::string& path);
void UnregisterTemporaryPath(const std::string& path);

// Removes every registered path (files and whole directories); safe to call from any thread,
// not from a signal handler.
void RemoveTemporaryPaths();

}  // namespace monolss
