// Evaluation speed on the real predictions in ../shared/kitti: loading and parsing every file
// plus all metrics (2D, AOS, BEV, 3D; R40 and R11), as `monolss eval` does. Reports the median
// and spread over --runs runs, each with --threads threads and, as a same-process baseline,
// with one thread, interleaved so that machine noise hits both alike; and the peak RSS.
//   monolss_eval_bench [--shared DIR] [--runs N] [--threads N]
// Targets (issue 2): lidar_car_val on val <= 2.5 s, monodle_val_dev <= 0.4 s, RSS <= 1 GB,
// with 2 threads; the official devkit takes ~29 s for the former on the same machines.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "monolss/core/eval/eval_input.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/kitti_root.h"

namespace {

struct Case {
  const char* predictions;
  const char* split;
};

double RunOnce(const std::string& kitti, const Case& c, int threads) {
  const auto start = std::chrono::steady_clock::now();
  const monolss::KittiRoot root(kitti);
  monolss::eval::EvalInputOptions input;
  input.num_threads = threads;
  const auto frames = monolss::eval::LoadEvalFrames(
      root.LabelDir(), kitti + "/predictions/" + c.predictions + "/data", root.ReadSplit(c.split),
      input);
  monolss::eval::EvalOptions options;
  options.num_threads = threads;
  const monolss::eval::EvalResult result = monolss::eval::Evaluate(frames, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (result.classes[0].curves[3].ap_r40[1] <= 0) std::abort();  // keep the work observable
  return seconds;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  std::string shared = "../shared";
  int runs = 5, threads = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--shared") shared = argv[i + 1];
    else if (flag == "--runs") runs = std::atoi(argv[i + 1]);
    else if (flag == "--threads") threads = std::atoi(argv[i + 1]);
  }
  const std::string kitti = shared + "/kitti";
  const Case cases[] = {{"lidar_car_val", "val"}, {"monodle_val_dev", "val_dev"}};
  std::printf("%-16s %8s %10s %10s %10s %12s %8s\n", "case", "threads", "median_s", "min_s",
              "max_s", "1thr_median", "speedup");
  for (const Case& c : cases) {
    RunOnce(kitti, c, threads);  // warm the page cache
    std::vector<double> parallel, single;
    for (int r = 0; r < runs; ++r) {
      parallel.push_back(RunOnce(kitti, c, threads));
      single.push_back(RunOnce(kitti, c, 1));
    }
    std::printf("%-16s %8d %10.3f %10.3f %10.3f %12.3f %8.2f\n", c.predictions, threads,
                Median(parallel), *std::min_element(parallel.begin(), parallel.end()),
                *std::max_element(parallel.begin(), parallel.end()), Median(single),
                Median(single) / Median(parallel));
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("peak RSS: %.1f MiB\n", usage.ru_maxrss / 1024.0);
  return 0;
}
