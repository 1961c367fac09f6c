// KITTI object label files: one object per line, 15 fields for ground truth, 16 for results
// (score last). Fields: type truncated occluded alpha x1 y1 x2 y2 h w l x y z ry [score].
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "monolss/core/box2d.h"
#include "monolss/core/box3d.h"

namespace monolss {

struct KittiObject {
  std::string type;       // "Car", "Pedestrian", "DontCare", ...
  double truncated = 0;   // 0..1 for ground truth; results often write -1 or 0
  int occluded = 0;       // 0 fully visible .. 3 unknown; results often write -1 or 0
  double alpha = -10;     // observation angle in [-pi, pi]; -10 = not given
  Box2D box;              // image box, pixels
  Box3D box3d;            // h w l, bottom-centre location, ry
  std::optional<double> score;  // results only
};

enum class LabelFormat {
  kGroundTruth,  // 15 fields per line (a 16th, a score, is accepted and kept)
  kResult,       // 16 fields; a file whose lines all have 15 fields is read as labels, score 1
};

struct LabelReadOptions {
  LabelFormat format = LabelFormat::kGroundTruth;
  // Skip malformed lines instead of throwing; they are counted in LabelReadStats.
  bool lenient = false;
};

struct LabelReadStats {
  int lines_read = 0;     // non-blank lines
  int lines_skipped = 0;  // malformed lines skipped in lenient mode
  std::string first_problem;  // message of the first skipped line
};

// Parses the text of a label file. `source` names it in error messages.
std::vector<KittiObject> ParseLabels(std::string_view text, const std::string& source,
                                     const LabelReadOptions& options = {},
                                     LabelReadStats* stats = nullptr);

std::vector<KittiObject> ReadLabelFile(const std::string& path,
                                       const LabelReadOptions& options = {},
                                       LabelReadStats* stats = nullptr);

// One line without newline: 15 fields, or 16 when the object has a score. Numbers are written
// with 2 decimals (KITTI's own precision) unless `decimals` says otherwise; the score gets at
// least 4 decimals so that ranking survives the round trip.
std::string FormatLabelLine(const KittiObject& object, int decimals = 2);

// The object as a reader of FormatLabelLine(object, decimals) sees it: what gets evaluated once
// it is written.
KittiObject AsWritten(const KittiObject& object, int decimals = 2);

// Writes all objects atomically (temporary file + rename).
void WriteLabelFile(const std::string& path, const std::vector<KittiObject>& objects,
                    int decimals = 2);

}  // namespace monolss
