// Refinement speed on the real monocular predictions in ../shared/kitti (monodle_val_dev over
// val_dev, 1885 frames): per-image mode on one thread (median ms per image over --runs runs),
// and sequence mode (one problem and one ground plane per recording) over growing numbers of
// val_dev frames of the largest recording day, to show how the sparse solve scales.
//   monolss_refine_bench [--shared DIR] [--runs N]
// Targets (issue 5): <= 5 ms per image on one thread; a whole recording day <= 10 s.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "monolss/apps/pipeline/refinement.h"
#include "bench/bench_timing.h"

namespace {

using monolss::geometry::RefineInput;

using monolss::bench::Median;
using monolss::bench::Seconds;

}  // namespace

int main(int argc, char** argv) {
  std::string shared = "../shared";
  int runs = 7;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    if (arg == "--shared") shared = argv[i + 1];
    else if (arg == "--runs") runs = std::max(1, std::atoi(argv[i + 1]));
  }
  monolss::pipeline::RefineFiles files;
  files.kitti_root = shared + "/kitti";
  files.split = "val_dev";
  files.det_dir = shared + "/kitti/predictions/monodle_val_dev/data";
  const monolss::pipeline::RefineSettings settings;  // one thread
  const std::vector<RefineInput> inputs = monolss::pipeline::LoadRefineInputs(files, settings.threads);
  const monolss::geometry::Refiner refiner(settings.RefinerOptions());
  size_t objects = 0;
  for (const RefineInput& in : inputs) objects += in.detections.size();

  std::vector<double> per_image;
  for (int r = 0; r < runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    refiner.RefineImages(inputs);
    per_image.push_back(1000 * Seconds(start) / inputs.size());
  }
  std::printf("per image, 1 thread: %zu frames, %zu objects; median %.3f ms per image "
              "(min %.3f, max %.3f, %d runs)\n",
              inputs.size(), objects, Median(per_image),
              *std::min_element(per_image.begin(), per_image.end()),
              *std::max_element(per_image.begin(), per_image.end()), runs);

  // The largest recording day: the frames with the most common P2.
  std::vector<RefineInput> day;
  for (const RefineInput& in : inputs) {
    if (in.P2 == inputs.front().P2) day.push_back(in);
  }
  std::printf("sequence mode, 1 thread, frames of one recording day (%zu in val_dev):\n", day.size());
  std::printf("%8s %9s %12s %14s\n", "frames", "objects", "seconds", "ms per frame");
  for (size_t n = 50;; n *= 2) {
    n = std::min(n, day.size());
    const std::vector<RefineInput> part(day.begin(), day.begin() + n);
    size_t part_objects = 0;
    for (const RefineInput& in : part) part_objects += in.detections.size();
    std::vector<double> times;
    for (int r = 0; r < std::max(3, runs / 2); ++r) {
      const auto start = std::chrono::steady_clock::now();
      monolss::geometry::RefineSummary summary;
      refiner.RefineSequence(part, &summary);
      times.push_back(Seconds(start));
    }
    std::printf("%8zu %9zu %12.3f %14.3f\n", n, part_objects, Median(times),
                1000 * Median(times) / n);
    if (n == day.size()) break;
  }
  return 0;
}
