// KITTI object test-server submissions (docs/submission.md): one <id>.txt per testing image at
// the root of a zip archive, every line a valid 16-field result. Validating and repairing lines,
// writing the archive deterministically and atomically, and checking any archive.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "monolss/core/kitti_label.h"

namespace monolss {

// The ids of KITTI's testing set: 000000 ... 007517.
std::vector<std::string> StandardTestIds();

// Empty when the object is a valid submission line, else why not: a KITTI class name, finite
// values, x1 < x2 and y1 < y2 inside the image (when width, height > 0; else x1, y1 >= 0),
// positive dimensions, z > 0, a score.
std::string ValidateSubmissionObject(const KittiObject& object, int width = 0, int height = 0);

// The line to submit for a detection: its 2D box clipped to the image, formatted (2-decimal
// geometry, 4-decimal score), parsed back and validated as written. nullopt when it cannot be
// made valid (non-finite values, nothing left inside the image, z <= 0, ...); *reason says why.
std::optional<std::string> SubmissionLine(const KittiObject& object, int width, int height,
                                          std::string* reason = nullptr);

struct SubmissionProblem {
  std::string file;  // the entry in the archive, or the archive itself
  int line = 0;      // 1-based; 0 for the whole file
  std::string message;
};
std::string FormatProblem(const SubmissionProblem& problem);  // "FILE:LINE: message"

// Every problem of one result file's text as the server reads it: 16 fields per line, the rules
// of ValidateSubmissionObject (image size unknown).
std::vector<SubmissionProblem> CheckSubmissionText(const std::string& text, const std::string& file);

// Writes DIR/<id>.txt of every id into a zip at `zip_path`: entries named <id>.txt at the root,
// in id order, deflated, with a fixed time stamp, so equal files give equal archive bytes. The
// archive is written under another name, checked (CheckSubmissionZip) and only then renamed over
// `zip_path`: an existing archive is only ever replaced by a valid one. Throws Error naming a
// missing file, the first problem of an invalid archive (leaving no file behind) or a write
// failure.
void WriteSubmissionZip(const std::string& zip_path, const std::vector<std::string>& ids,
                        const std::string& dir);
// The same with each id's file given by path (files[i] holds ids[i]'s lines).
void WriteSubmissionZip(const std::string& zip_path, const std::vector<std::string>& ids,
                        const std::vector<std::string>& files);

// Every problem of an archive: folders, entries that are not <id>.txt of an expected id, missing
// ids, and every invalid line. Empty when the archive is what the server accepts.
std::vector<SubmissionProblem> CheckSubmissionZip(const std::string& zip_path,
                                                  const std::vector<std::string>& expected_ids);

}  // namespace monolss
