// The pipeline under `monolss demo`, the embedded default job: a small synthetic KITTI-format
// scene set, detector-like predictions (with depth sidecars) for its val split, refined with the
// Ceres refiner and evaluated before and after like `monolss refine-eval`, with a picture.
#pragma once

#include <cstdint>
#include <string>

namespace monolss::pipeline {

struct DemoOptions {
  std::string out;  // the whole job as one set; empty: a new directory in /tmp
  int frames = 200;
  uint64_t seed = 2024;
  int threads = 0;  // 0: one per core
  bool overwrite = false;

  // Throws Error for options out of range.
  void Validate() const;
};

struct DemoResult {
  std::string out;     // where the set is
  std::string report;  // the tables and paths `monolss demo` prints
};

DemoResult RunDemo(const DemoOptions& options);

}  // namespace monolss::pipeline
