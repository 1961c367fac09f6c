// Outputs are never left half-written: they are written to a temporary file beside the target
// and renamed over it, which is atomic on POSIX file systems.
#pragma once

#include <string>
#include <string_view>

namespace monolss {

// Throws Error naming the path when the file cannot be written.
void WriteFileAtomically(const std::string& path, std::string_view contents);

// The name beside `path` under which this process writes it before renaming it into place:
// STEM.tmp.PID.N.EXT (the extension kept, for writers that choose a format by it; N counts).
std::string TemporarySibling(const std::string& path);

// Removes the temporaries of `path` (TemporarySibling's names, and names they begin) that runs
// no longer alive left beside it, e.g. a run killed with -9. Directories are never touched.
void RemoveStaleTemporaries(const std::string& path);

// Creates a directory and its parents; throws Error when that fails or a file is in the way.
void EnsureDirectory(const std::string& path);

}  // namespace monolss
