#include "monolss/core/submission.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include <fmt/format.h>
#include <zip.h>

#include "monolss/core/atomic_file.h"
#include "monolss/core/crc32.h"
#include "monolss/core/error.h"
#include "monolss/core/interrupt_cleanup.h"
#include "monolss/core/text_fields.h"
#include "monolss/core/zip_writer.h"

namespace monolss {
namespace {

const std::set<std::string>& KittiClassNames() {
  static const std::set<std::string> names = {"Car",     "Van",     "Truck", "Pedestrian",
                                              "Person_sitting", "Cyclist", "Tram",  "Misc"};
  return names;
}

bool AllFinite(const KittiObject& o) {
  const Box3D& b = o.box3d;
  for (double v : {o.truncated, o.alpha, o.box.x1, o.box.y1, o.box.x2, o.box.y2, b.h, b.w, b.l,
                   b.x, b.y, b.z, b.ry}) {
    if (!std::isfinite(v)) return false;
  }
  return !o.score || std::isfinite(*o.score);
}

}  // namespace

std::vector<std::string> StandardTestIds() {
  std::vector<std::string> ids;
  for (int i = 0; i < 7518; ++i) ids.push_back(fmt::format("{:06d}", i));
  return ids;
}

std::string ValidateSubmissionObject(const KittiObject& o, int width, int height) {
  if (!KittiClassNames().count(o.type)) return "'" + o.type + "' is not a KITTI class";
  if (!AllFinite(o)) return "a value is not finite";
  if (!o.score) return "no score (16th field)";
  if (!(o.box.x1 < o.box.x2 && o.box.y1 < o.box.y2)) return "2D box with x1 >= x2 or y1 >= y2";
  if (o.box.x1 < 0 || o.box.y1 < 0) return "2D box outside the image (negative)";
  if (width > 0 && height > 0 && (o.box.x2 > width - 1 || o.box.y2 > height - 1)) {
    return fmt::format("2D box outside the {}x{} image", width, height);
  }
  if (!(o.box3d.h > 0 && o.box3d.w > 0 && o.box3d.l > 0)) return "dimensions must be positive";
  if (!(o.box3d.z > 0)) return "z must be positive";
  return "";
}

std::optional<std::string> SubmissionLine(const KittiObject& object, int width, int height,
                                          std::string* reason) {
  auto fail = [&](const std::string& why) -> std::optional<std::string> {
    if (reason) *reason = why;
    return std::nullopt;
  };
  if (!AllFinite(object)) return fail("a value is not finite");
  KittiObject o = object;
  o.box.x1 = std::clamp(o.box.x1, 0.0, width - 1.0);
  o.box.x2 = std::clamp(o.box.x2, 0.0, width - 1.0);
  o.box.y1 = std::clamp(o.box.y1, 0.0, height - 1.0);
  o.box.y2 = std::clamp(o.box.y2, 0.0, height - 1.0);
  const std::string line = FormatLabelLine(o);
  // What the server will read: the written text, parsed back.
  std::vector<KittiObject> parsed;
  try {
    parsed = ParseLabels(line, "line", {LabelFormat::kResult, false});
  } catch (const Error& e) {
    return fail(e.what());
  }
  if (parsed.size() != 1) return fail("did not format as one line");
  const std::string problem = ValidateSubmissionObject(parsed[0], width, height);
  if (!problem.empty()) return fail(problem);
  return line;
}

std::string FormatProblem(const SubmissionProblem& p) {
  return p.line > 0 ? fmt::format("{}:{}: {}", p.file, p.line, p.message)
                    : fmt::format("{}: {}", p.file, p.message);
}

std::vector<SubmissionProblem> CheckSubmissionText(const std::string& text, const std::string& file) {
  std::vector<SubmissionProblem> problems;
  const std::vector<std::string_view> lines = SplitLines(text);
  for (size_t n = 0; n < lines.size(); ++n) {
    const int line = static_cast<int>(n + 1);
    if (IsBlank(lines[n])) continue;  // fscanf skips white space: harmless
    const size_t fields = SplitFields(lines[n]).size();
    if (fields != 16) {
      problems.push_back({file, line, fmt::format("{} fields, expected 16", fields)});
      continue;
    }
    const std::string source = file + ":" + std::to_string(line);
    try {
      const std::vector<KittiObject> o = ParseLabels(lines[n], source, {LabelFormat::kResult, false});
      const std::string problem = ValidateSubmissionObject(o.at(0));
      if (!problem.empty()) problems.push_back({file, line, problem});
    } catch (const Error& e) {
      // The parser names its one line "FILE:LINE:1: "; the problem names the file and line itself.
      std::string message = e.what();
      if (message.rfind(source + ":1: ", 0) == 0) message.erase(0, source.size() + 4);
      problems.push_back({file, line, message});
    }
  }
  return problems;
}

void WriteSubmissionZip(const std::string& zip_path, const std::vector<std::string>& ids,
                        const std::string& dir) {
  std::vector<std::string> files;
  for (const std::string& id : ids) files.push_back(dir + "/" + id + ".txt");
  WriteSubmissionZip(zip_path, ids, files);
}

void WriteSubmissionZip(const std::string& zip_path, const std::vector<std::string>& ids,
                        const std::vector<std::string>& files) {
  if (files.size() != ids.size()) throw Error(zip_path + ": one file per id expected");
  std::vector<std::string> contents;
  contents.reserve(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!std::filesystem::exists(files[i])) {
      throw Error(files[i] + ": missing result file for id " + ids[i]);
    }
    contents.push_back(ReadTextFile(files[i]));
  }
  std::vector<ZipEntry> entries;
  for (size_t i = 0; i < ids.size(); ++i) entries.push_back({ids[i] + ".txt", contents[i], true});
  // Written and checked under another name first: a failed run leaves the archive that was
  // there before (and no invalid file) in place.
  const std::string staging = TemporarySibling(zip_path);
  RegisterTemporaryPath(staging);
  WriteZipAtomically(staging, entries);
  const std::vector<SubmissionProblem> problems = CheckSubmissionZip(staging, ids);
  std::error_code ignored;
  if (!problems.empty()) {
    std::filesystem::remove(staging, ignored);
    UnregisterTemporaryPath(staging);
    throw Error(zip_path + ": not written, the archive would be invalid: " + FormatProblem(problems.front()));
  }
  std::error_code renamed;
  std::filesystem::rename(staging, zip_path, renamed);
  if (renamed) std::filesystem::remove(staging, ignored);
  UnregisterTemporaryPath(staging);  // only now: a stop before the rename still removes it
  if (renamed) throw Error(zip_path + ": cannot write the archive");
}

std::vector<SubmissionProblem> CheckSubmissionZip(const std::string& zip_path,
                                                  const std::vector<std::string>& expected_ids) {
  std::vector<SubmissionProblem> problems;
  int error = 0;
  zip_t* archive = zip_open(zip_path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &error);
  if (!archive) {
    zip_error_t e;
    zip_error_init_with_code(&e, error);
    problems.push_back({zip_path, 0, std::string("not a readable zip archive: ") + zip_error_strerror(&e)});
    zip_error_fini(&e);
    return problems;
  }
  const std::set<std::string> expected(expected_ids.begin(), expected_ids.end());
  std::set<std::string> seen;
  const zip_int64_t count = zip_get_num_entries(archive, 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    const char* raw = zip_get_name(archive, i, 0);
    const std::string name = raw ? raw : "";
    if (name.find('/') != std::string::npos) {
      problems.push_back({name, 0, "inside a folder: files must be at the archive's root"});
      continue;
    }
    const std::string id = name.size() > 4 && name.substr(name.size() - 4) == ".txt"
                               ? name.substr(0, name.size() - 4)
                               : "";
    if (id.empty() || !expected.count(id)) {
      problems.push_back({name, 0, "not the result file of an expected id"});
      continue;
    }
    if (!seen.insert(id).second) {
      problems.push_back({name, 0, "appears twice"});
      continue;
    }
    zip_stat_t st;
    zip_file_t* f = zip_stat_index(archive, i, 0, &st) == 0 ? zip_fopen_index(archive, i, 0) : nullptr;
    std::string text(f ? st.size : 0, '\0');
    if (!f || zip_fread(f, text.data(), st.size) != static_cast<zip_int64_t>(st.size)) {
      problems.push_back({name, 0, "cannot be read from the archive"});
      if (f) zip_fclose(f);
      continue;
    }
    zip_fclose(f);
    if ((st.valid & ZIP_STAT_CRC) && Crc32(text) != st.crc) {
      problems.push_back({name, 0, "fails its CRC check: the archive is damaged"});
      continue;
    }
    for (SubmissionProblem& p : CheckSubmissionText(text, name)) problems.push_back(std::move(p));
  }
  zip_discard(archive);
  std::vector<std::string> missing;
  for (const std::string& id : expected_ids) {
    if (!seen.count(id)) missing.push_back(id);
  }
  if (!missing.empty()) {
    std::string list;
    for (size_t i = 0; i < std::min<size_t>(missing.size(), 10); ++i) list += " " + missing[i] + ".txt";
    if (missing.size() > 10) list += fmt::format(" ... ({} in all)", missing.size());
    problems.push_back({zip_path, 0, fmt::format("{} expected file(s) missing:{}", missing.size(), list)});
  }
  return problems;
}

}  // namespace monolss
