// Outputs are never left half-written: they are written to a temporary file beside the target
// and renamed over it, which is atomic on POSIX file systems.
#pragma once

#include <string>
#include <string_view>

namespace monolss {

// Throws Error naming the path when the file cannot be written.
void WriteFileAtomically(const std::string& path, std::string_view contents);

// Creates a directory and its parents; throws Error when that fails or a file is in the way.
void EnsureDirectory(const std::string& path);

}  // namespace monolss
