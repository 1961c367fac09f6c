#include "monolss/apps/pipeline/submit_record.h"

#include <filesystem>
#include <set>

#include <fmt/format.h>

#include "monolss/core/atomic_file.h"
#include "monolss/core/crc32.h"
#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"

namespace monolss::pipeline {
namespace {

std::string FormatRecord(const SubmitRecord& record) {
  std::string text = "# the settings of the monolss submit run that writes this directory\n";
  for (const auto& [key, value] : record.settings) text += key + ": " + value + "\n";
  return text + "shard: " + record.shard + "\n";
}

SubmitRecord ReadRecord(const std::string& path) {
  SubmitRecord record;
  const std::string text = ReadTextFile(path);
  const std::vector<std::string_view> lines = SplitLines(text);
  for (size_t n = 0; n < lines.size(); ++n) {
    if (IsBlank(lines[n]) || lines[n][0] == '#') continue;
    const size_t colon = lines[n].find(": ");
    if (colon == std::string_view::npos) ThrowLineError({path, static_cast<int>(n + 1)}, "expected 'key: value'");
    const std::string key(lines[n].substr(0, colon)), value(lines[n].substr(colon + 2));
    if (key == "shard") {
      record.shard = value;
    } else {
      record.settings.emplace_back(key, value);
    }
  }
  return record;
}

// The first setting in which `found` differs from `expected`, as a sentence; "" when none.
std::string FirstDifference(const SubmitRecord& expected, const SubmitRecord& found) {
  for (size_t i = 0; i < std::max(expected.settings.size(), found.settings.size()); ++i) {
    const auto missing = std::make_pair(std::string("(setting)"), std::string("(none)"));
    const auto& e = i < expected.settings.size() ? expected.settings[i] : missing;
    const auto& f = i < found.settings.size() ? found.settings[i] : missing;
    if (e != f) return fmt::format("{} was {}, now {}", f.first, f.second, e.first == f.first ? e.second : e.first);
  }
  return "";
}

}  // namespace

SubmitRecord MakeSubmitRecord(const SubmitSettings& s) {
  std::string ids;
  for (const std::string& id : s.ids) ids += id + "\n";
  SubmitRecord record;
  record.settings = {
      {"weights", fmt::format("crc32 {:08x}, {} bytes", FileCrc32(s.weights_path),
                              std::filesystem::file_size(s.weights_path))},
      {"threshold", fmt::format("{}", s.threshold)},
      {"refine", s.refine ? "yes (default refiner options)" : "no"},
      {"skip-missing", s.skip_missing ? "yes" : "no"},
      {"split", fmt::format("{} ids, crc32 {:08x}", s.ids.size(), Crc32(ids))},
  };
  record.shard = fmt::format("{}/{}", s.shard_index, s.shard_count);
  return record;
}

void RecordOrCheckSubmitRun(const std::string& work_dir, const SubmitRecord& record, bool has_results) {
  const std::string path = work_dir + "/" + kSubmitRecordName;
  if (!has_results) {  // a new run (or one that failed before its first result): this run's record
    WriteFileAtomically(path, FormatRecord(record));
    return;
  }
  if (!std::filesystem::exists(path)) {
    throw Error(path + ": missing, so the results already in " + work_dir +
                " cannot be matched to this run's settings; start again in an empty work directory");
  }
  const SubmitRecord found = ReadRecord(path);
  const std::string difference = FirstDifference(record, found);
  if (!difference.empty() || found.shard != record.shard) {
    throw Error(path + ": this work directory belongs to a run with other settings (" +
                (difference.empty() ? "shard was " + found.shard + ", now " + record.shard : difference) +
                "); resume with the same settings, or use another work directory");
  }
}

bool CheckSubmitPartsAgree(const std::vector<std::string>& work_dirs) {
  int recorded = 0;
  for (const std::string& dir : work_dirs) recorded += std::filesystem::exists(dir + "/" + kSubmitRecordName);
  if (recorded == 0) return false;
  std::set<std::string> shards;
  SubmitRecord first;
  for (size_t i = 0; i < work_dirs.size(); ++i) {
    const std::string path = work_dirs[i] + "/" + kSubmitRecordName;
    if (!std::filesystem::exists(path)) {
      throw Error(path + ": missing, while other parts have theirs: is " + work_dirs[i] +
                  " a work directory of the same monolss submit run?");
    }
    const SubmitRecord record = ReadRecord(path);
    if (i == 0) first = record;
    if (const std::string difference = FirstDifference(record, first); !difference.empty()) {
      throw Error(path + ": this part comes from a run with other settings than " + work_dirs[0] + " (" +
                  difference + ")");
    }
    if (!shards.insert(record.shard).second) throw Error(path + ": shard " + record.shard + " is given twice");
  }
  return true;
}

}  // namespace monolss::pipeline
