// Writing zip archives (submissions, torch.save checkpoints): atomically, and reproducibly.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace monolss {

struct ZipEntry {
  std::string name;
  std::string_view bytes;  // must stay valid until WriteZipAtomically returns
  bool deflate = false;    // else stored uncompressed
};

// Writes the entries, in order, to a temporary file beside `path` and renames it over `path`, so
// an existing file is only ever replaced by a complete archive. Every entry gets the same time
// stamp and mode: equal entries give equal bytes. Throws Error naming `path` on failure.
void WriteZipAtomically(const std::string& path, const std::vector<ZipEntry>& entries);

}  // namespace monolss
