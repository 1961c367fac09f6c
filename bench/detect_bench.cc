// Detection speed: one 1242x375 KITTI image (preprocessing, network, decoding) on CPU,
// median of --runs runs after warm-up, with --threads threads.
//   monolss_detect_bench --weights CHECKPOINT --image PNG --calib TXT [--runs 10] [--threads 2]
// Target (network issue): <= 0.45 s per image and >= 2x a plain eager run (NCHW, unfused
// BatchNorm, glibc's default allocator settings), both measured here, interleaved. The dense part is
// ~126 GFLOP; the GFLOP/s printed use that count.
#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/calibration.h"
#include "nn/detector.h"

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
  std::string weights, image_path, calib_path;
  int runs = 10, threads = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--weights") weights = argv[i + 1];
    if (flag == "--image") image_path = argv[i + 1];
    if (flag == "--calib") calib_path = argv[i + 1];
    if (flag == "--runs") runs = std::atoi(argv[i + 1]);
    if (flag == "--threads") threads = std::atoi(argv[i + 1]);
  }
  if (weights.empty() || image_path.empty() || calib_path.empty()) {
    std::fprintf(stderr, "usage: %s --weights F --image PNG --calib TXT [--runs N] [--threads N]\n", argv[0]);
    return 2;
  }
  const cv::Mat image = cv::imread(image_path);
  const monolss::Calibration calib = monolss::ReadCalibrationFile(calib_path);
  // The optimised detector and the plain eager network, interleaved so that machine noise hits
  // both alike.
  monolss::DetectorOptions options;
  options.weights_path = weights;
  options.num_threads = threads;
  const monolss::Detector optimised(options);
  options.optimize = false;
  const monolss::Detector eager(options);
  for (int w = 0; w < 2; ++w) {  // warm-up
    optimised.Detect(image, calib);
    eager.Detect(image, calib);
  }
  std::vector<double> fast, plain;
  // The baseline also gets glibc's default allocator behaviour (mmap above 128 KiB, trimming),
  // the optimised run the settings of DESIGN.md's measured pitfalls.
  const auto allocator = [](bool tuned) {
    mallopt(M_MMAP_THRESHOLD, tuned ? 32 << 20 : 128 << 10);
    mallopt(M_TRIM_THRESHOLD, tuned ? 1 << 30 : 128 << 10);
    mallopt(M_TOP_PAD, tuned ? 64 << 20 : 0);
  };
  const auto time = [&](const monolss::Detector& d, std::vector<double>* out) {
    allocator(&d == &optimised);
    const auto start = std::chrono::steady_clock::now();
    d.Detect(image, calib);
    out->push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  };
  for (int r = 0; r < runs; ++r) {
    time(optimised, &fast);
    time(eager, &plain);
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("threads %d, %d runs each, one %dx%d image:\n", threads, runs, image.cols, image.rows);
  std::printf("  optimised: median %.3f s (min %.3f) = %.0f GFLOP/s\n", median(fast),
              *std::min_element(fast.begin(), fast.end()), 126.2 / median(fast));
  std::printf("  eager:     median %.3f s (min %.3f) = %.0f GFLOP/s\n", median(plain),
              *std::min_element(plain.begin(), plain.end()), 126.2 / median(plain));
  std::printf("  speed-up %.2fx; peak RSS %.0f MiB (both detectors loaded)\n",
              median(plain) / median(fast), usage.ru_maxrss / 1024.0);
  return 0;
}
