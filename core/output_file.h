// The rule for single-file outputs (--json, submit --out, a --viz or --video video, --preview and
// --plot pictures; docs/data_safety.md): a file already at the output's path is replaced only when
// it is recognisably an earlier output of the same kind, or with --overwrite. Anything else there
// (a user's notes.json, a text file named s.zip) is refused before any work is done.
#pragma once

#include <functional>
#include <string>

namespace monolss {

// Throws Error naming `what` and `path` when `path` holds a file that is_earlier_output (given
// the file's first 4 MB) does not recognise, unless overwrite. Nothing at `path` is fine.
// Removes the temporaries of `path` that killed runs left beside it.
void CheckReplaceable(const std::string& what, const std::string& path,
                      const std::function<bool(const std::string& head)>& is_earlier_output, bool overwrite);

// An earlier JSON document of `schema` ("monolss.eval/1"), as monolss writes them.
bool IsJsonOfSchema(const std::string& head, const std::string& schema);
// A zip archive (what `monolss submit` writes).
bool IsZipArchive(const std::string& head);
// A PNG or JPEG picture.
bool IsPicture(const std::string& head);
// A video in one of the containers monolss writes: AVI, MP4 or Matroska.
bool IsVideoFile(const std::string& head);

}  // namespace monolss
