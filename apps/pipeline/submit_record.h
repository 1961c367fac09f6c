// What a submission's results depend on, recorded in its work directory (WORK/.monolss-submit,
// "key: value" lines) when a run starts, so that `--resume` never mixes results of two different
// runs in one archive and `submit merge` never joins shards of different runs.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace monolss::pipeline {

inline constexpr const char* kSubmitRecordName = ".monolss-submit";

struct SubmitRecord {
  std::vector<std::pair<std::string, std::string>> settings;  // in order: weights, threshold, ...
  std::string shard;                                          // "I/N": differs between shards
};

struct SubmitSettings {
  std::string weights_path;
  double threshold = 0;
  bool refine = false, skip_missing = false;
  std::vector<std::string> ids;  // the whole split, in order
  int shard_index = 0, shard_count = 1;
};
SubmitRecord MakeSubmitRecord(const SubmitSettings& settings);

// A work directory without results gets this run's record; one with results must hold the same
// record (else Error naming the first setting that differs), or is refused without one.
void RecordOrCheckSubmitRun(const std::string& work_dir, const SubmitRecord& record, bool has_results);

// The parts of a merge must come from one run: the same settings, each shard once. Parts without
// records (results of another program) are accepted when no part has one; returns whether the
// parts had records.
bool CheckSubmitPartsAgree(const std::vector<std::string>& work_dirs);

}  // namespace monolss::pipeline
