#include "monolss/core/kitti_label.h"

#include <cstdio>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"

namespace monolss {
namespace {

constexpr const char* kFieldNames[16] = {"type", "truncated", "occluded", "alpha", "x1", "y1",
                                         "x2",   "y2",        "h",        "w",     "l",  "x",
                                         "y",    "z",         "ry",       "score"};

std::string FieldName(int index) {
  return std::to_string(index + 1) + " (" + kFieldNames[index] + ")";
}

KittiObject ParseObject(const std::vector<std::string_view>& fields, const TextLocation& where,
                        LabelFormat format) {
  KittiObject object;
  object.type = std::string(fields[0]);
  double v[16];
  for (size_t i = 1; i < fields.size(); ++i) {
    v[i] = ParseFiniteDouble(fields[i], where, FieldName(static_cast<int>(i)));
  }
  object.truncated = v[1];
  if (format == LabelFormat::kGroundTruth) {
    object.occluded = ParseIntegral(fields[2], where, FieldName(2));
  } else {
    // Result files carry placeholders here (-1, 0, 0.00); the evaluator never reads them.
    object.occluded = v[2] == static_cast<int>(v[2]) ? static_cast<int>(v[2]) : -1;
  }
  object.alpha = v[3];
  object.box = Box2D{v[4], v[5], v[6], v[7]};
  object.box3d = Box3D{v[8], v[9], v[10], v[11], v[12], v[13], v[14]};
  if (fields.size() == 16) object.score = v[15];
  return object;
}

}  // namespace

std::vector<KittiObject> ParseLabels(std::string_view text, const std::string& source,
                                     const LabelReadOptions& options, LabelReadStats* stats) {
  LabelReadStats local_stats;
  LabelReadStats& st = stats ? *stats : local_stats;
  std::vector<KittiObject> objects;
  // A result file read as labels (all lines with 15 fields) must be consistently so.
  int result_width = 0;
  const std::vector<std::string_view> lines = SplitLines(text);
  for (size_t n = 0; n < lines.size(); ++n) {
    if (IsBlank(lines[n])) continue;
    ++st.lines_read;
    const TextLocation where{source, static_cast<int>(n + 1)};
    try {
      const std::vector<std::string_view> fields = SplitFields(lines[n]);
      const size_t count = fields.size();
      if (options.format == LabelFormat::kGroundTruth) {
        if (count != 15 && count != 16) {
          ThrowLineError(where, "expected 15 fields (type truncated occluded alpha x1 y1 x2 y2 h w"
                                " l x y z ry), found " + std::to_string(count));
        }
      } else {
        if (count != 15 && count != 16) {
          ThrowLineError(where, "expected 16 fields (type truncated occluded alpha x1 y1 x2 y2 h "
                                "w l x y z ry score), found " + std::to_string(count));
        }
        if (result_width == 0) result_width = static_cast<int>(count);
        if (static_cast<int>(count) != result_width) {
          ThrowLineError(where, "found " + std::to_string(count) + " fields, but earlier lines of"
                                " this file have " + std::to_string(result_width));
        }
      }
      KittiObject object = ParseObject(fields, where, options.format);
      if (options.format == LabelFormat::kResult && !object.score) object.score = 1.0;
      objects.push_back(std::move(object));
    } catch (const Error& error) {
      if (!options.lenient) throw;
      if (st.lines_skipped++ == 0) st.first_problem = error.what();
    }
  }
  return objects;
}

std::vector<KittiObject> ReadLabelFile(const std::string& path, const LabelReadOptions& options,
                                       LabelReadStats* stats) {
  return ParseLabels(ReadTextFile(path), path, options, stats);
}

KittiObject AsWritten(const KittiObject& object, int decimals) {
  const LabelFormat format = object.score ? LabelFormat::kResult : LabelFormat::kGroundTruth;
  return ParseLabels(FormatLabelLine(object, decimals), "formatted object", {format, false}).at(0);
}

std::string FormatLabelLine(const KittiObject& o, int decimals) {
  char buffer[512];
  const int d = decimals;
  const Box3D& b = o.box3d;
  int n = std::snprintf(buffer, sizeof(buffer),
                        "%s %.*f %d %.*f %.*f %.*f %.*f %.*f %.*f %.*f %.*f %.*f %.*f %.*f %.*f",
                        o.type.c_str(), d, o.truncated, o.occluded, d, o.alpha, d, o.box.x1, d,
                        o.box.y1, d, o.box.x2, d, o.box.y2, d, b.h, d, b.w, d, b.l, d, b.x, d, b.y,
                        d, b.z, d, b.ry);
  std::string line(buffer, std::min<int>(n, sizeof(buffer) - 1));
  if (o.score) {
    std::snprintf(buffer, sizeof(buffer), " %.*f", std::max(d, 4), *o.score);
    line += buffer;
  }
  return line;
}

void WriteLabelFile(const std::string& path, const std::vector<KittiObject>& objects,
                    int decimals) {
  std::string text;
  for (const KittiObject& object : objects) text += FormatLabelLine(object, decimals) + "\n";
  WriteFileAtomically(path, text);
}

}  // namespace monolss
