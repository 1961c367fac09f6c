// Whole-process costs of the monolss command: wall time (start-up included) and peak RSS of
//   monolss --help
//   monolss eval --kitti-root K --split val --det-dir lidar_car_val (2 threads)
//   monolss detect on one 1242x375 image (2 threads)
// each the median of --runs runs. With --baseline OTHER_MONOLSS, the same commands of another
// build run interleaved with ours, for before/after numbers in one run on one machine.
//   monolss_process_bench --monolss build/release/monolss --shared ../shared [--runs 10]
//                         [--baseline OTHER/monolss]
// Targets (the torch-free detector issue): --help <= 30 ms, eval <= 0.5 s, detect peak RSS
// <= 450 MB.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/bench_timing.h"

namespace {

struct Measurement {
  double seconds = 0, rss_mib = 0;
  int exit_code = -1;
};

// Runs argv with stdout and stderr to /dev/null; the child's own peak RSS from wait4.
Measurement Run(const std::vector<std::string>& args) {
  const auto start = std::chrono::steady_clock::now();
  std::fflush(stdout);  // else the child inherits and writes out our buffered lines
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  Measurement m;
  m.seconds = monolss::bench::Seconds(start);
  m.rss_mib = usage.ru_maxrss / 1024.0;
  m.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  std::string monolss, baseline, shared = "../shared";
  int runs = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--monolss") monolss = argv[i + 1];
    if (flag == "--baseline") baseline = argv[i + 1];
    if (flag == "--shared") shared = argv[i + 1];
    if (flag == "--runs") runs = std::atoi(argv[i + 1]);
  }
  if (monolss.empty()) {
    std::fprintf(stderr, "usage: %s --monolss PATH [--shared DIR] [--runs N] [--baseline PATH]\n", argv[0]);
    return 2;
  }
  const std::string kitti = shared + "/kitti", fixtures = shared + "/fixtures/monolss_reference";
  const std::string out = (std::filesystem::temp_directory_path() / ("monolss_process_bench_" + std::to_string(getpid()))).string();
  struct Case {
    const char* name;
    std::vector<std::string> args;
  };
  const std::vector<Case> cases = {
      {"--help", {"--help"}},
      {"eval lidar_car_val", {"eval", "--kitti-root", kitti, "--split", "val", "--det-dir",
                              kitti + "/predictions/lidar_car_val/data", "--threads", "2"}},
      {"detect one image", {"detect", "--weights", fixtures + "/checkpoint_zip.pth", "--image",
                            kitti + "/training/image_2/000001.png", "--calib", kitti + "/training/calib/000001.txt",
                            "--out", out, "--threads", "2"}},
  };
  std::vector<std::string> programs = {monolss};
  if (!baseline.empty()) programs.push_back(baseline);
  std::printf("%d runs each, medians (interleaved)\n", runs);
  for (const Case& c : cases) {
    std::vector<std::vector<double>> seconds(programs.size()), rss(programs.size());
    std::vector<int> exit_codes(programs.size(), 0);
    for (int r = 0; r < runs + 1; ++r) {  // the first round warms the page cache
      for (size_t p = 0; p < programs.size(); ++p) {
        std::vector<std::string> args = {programs[p]};
        args.insert(args.end(), c.args.begin(), c.args.end());
        std::filesystem::remove_all(out);
        const Measurement m = Run(args);
        exit_codes[p] = m.exit_code;
        if (r == 0) continue;
        seconds[p].push_back(m.seconds);
        rss[p].push_back(m.rss_mib);
      }
    }
    for (size_t p = 0; p < programs.size(); ++p) {
      std::printf("  %-20s %-40s %8.3f s  peak RSS %6.0f MiB%s\n", c.name, programs[p].c_str(),
                  monolss::bench::Median(seconds[p]), monolss::bench::Median(rss[p]),
                  exit_codes[p] == 0 ? "" : "  (FAILED)");
    }
  }
  std::filesystem::remove_all(out);
  return 0;
}
