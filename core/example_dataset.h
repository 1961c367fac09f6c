// A small KITTI-format example the project generates itself (no KITTI data is shipped): random
// but physically consistent street scenes as labels and calibrations, plus detector-like results
// with depth-dependent errors, misses, false positives and quality-correlated scores. It is the
// embedded default of `monolss demo`; the synthetic-scenes module will supersede it.
#pragma once

#include <cstdint>
#include <string>

namespace monolss {

struct ExampleDatasetOptions {
  int num_frames = 60;
  uint32_t seed = 2024;
};

struct ExampleDatasetPaths {
  std::string root;         // OUT/kitti: training/{label_2,calib}, ImageSets/val.txt
  std::string split_path;   // OUT/kitti/ImageSets/val.txt
  std::string results_dir;  // OUT/results/data
};

// Writes the example under `out_dir`; deterministic for a seed.
ExampleDatasetPaths WriteExampleDataset(const std::string& out_dir,
                                        const ExampleDatasetOptions& options = {});

}  // namespace monolss
