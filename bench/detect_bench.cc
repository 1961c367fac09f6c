// Detection speed: one 1242x375 KITTI image (preprocessing, network, decoding) on CPU,
// median of --runs runs after warm-up, with --threads threads.
//   monolss_detect_bench --weights CHECKPOINT --image PNG --calib TXT [--runs 10] [--threads 2]
//                        [--threshold 0.2]
// The optimised path runs the RoI stage only on peaks that reach the threshold: the fixture
// checkpoint (a near-untrained net) has none at the official 0.2, so --threshold 0 (all 50 RoIs)
// gives the worst case.
// The torch-free Detector (the oneDNN engine) is timed interleaved with the eager LibTorch
// network of training (NCHW, unfused BatchNorm, the dense 2D heads, LibTorch's layer-by-layer
// convolutions), which is also the second reference of the parity tests.
// Targets: the Detector's median <= 0.21 s per 1242x375 image on 2 threads (the torch-free
// detector issue), >= 2x the eager run. Both run on glibc's default allocator: this program
// never calls mallopt (a fixed setting would disable glibc's dynamic mmap threshold); the
// engine allocates its buffers once and does not depend on it.
// FLOP counts: the full dense network is ~126.2 GFLOP; the optimised path skips the dense
// offset_2d/size_2d heads (2 x 9.09 GFLOP, evaluated at the 50 peaks instead), ~108.0 GFLOP, and
// its Winograd convolutions do fewer multiplications, so its GFLOP/s is "direct-convolution
// equivalent".
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "bench/bench_timing.h"
#include "monolss/core/calibration.h"
#include "monolss/nn/detect/detector.h"
#include "monolss/nn/torchio/torch_file.h"
#include "monolss/nn/train/internal/detect_net.h"
#include "monolss/nn/train/internal/state_dict.h"

int main(int argc, char** argv) {
  std::string weights, image_path, calib_path;
  int runs = 10, threads = 2;
  double threshold = 0.2;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--weights") weights = argv[i + 1];
    if (flag == "--image") image_path = argv[i + 1];
    if (flag == "--calib") calib_path = argv[i + 1];
    if (flag == "--runs") runs = std::atoi(argv[i + 1]);
    if (flag == "--threads") threads = std::atoi(argv[i + 1]);
    if (flag == "--threshold") threshold = std::atof(argv[i + 1]);
  }
  if (weights.empty() || image_path.empty() || calib_path.empty()) {
    std::fprintf(stderr, "usage: %s --weights F --image PNG --calib TXT [--runs N] [--threads N]\n", argv[0]);
    return 2;
  }
  const cv::Mat image = cv::imread(image_path);
  const monolss::Calibration calib = monolss::ReadCalibrationFile(calib_path);
  monolss::detect::DetectorOptions options;
  options.weights_path = weights;
  options.num_threads = threads;
  options.score_threshold = threshold;
  const monolss::detect::Detector optimised(options);
  torch::set_num_threads(threads);  // this program's setting, for the LibTorch baseline
  monolss::train::MonoLssNet net;
  monolss::train::LoadStateDict(*net, monolss::torchio::ReadTorchFile(weights), weights);
  net->eval();
  const auto eager = [&] { return monolss::train::DetectWithNetwork(*net, options, {image}, {calib}); };
  size_t detections = 0;
  for (int w = 0; w < 2; ++w) {  // warm-up
    detections = optimised.Detect(image, calib).size();
    eager();
  }
  // Interleaved, so that machine noise hits both alike.
  std::vector<double> fast, plain;
  for (int r = 0; r < runs; ++r) {
    auto start = std::chrono::steady_clock::now();
    optimised.Detect(image, calib);
    fast.push_back(monolss::bench::Seconds(start));
    start = std::chrono::steady_clock::now();
    eager();
    plain.push_back(monolss::bench::Seconds(start));
  }
  const double fast_median = monolss::bench::Median(fast), plain_median = monolss::bench::Median(plain);
  const double fast_min = *std::min_element(fast.begin(), fast.end());
  const double plain_min = *std::min_element(plain.begin(), plain.end());
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("threads %d, %d runs each, one %dx%d image, threshold %g (%zu detections):\n", threads, runs,
              image.cols, image.rows, threshold, detections);
  std::printf("  detector:  median %.3f s (min %.3f) = %.0f GFLOP/s direct-equivalent (108.0 GFLOP)\n",
              fast_median, fast_min, 108.0 / fast_median);
  std::printf("  eager LibTorch: median %.3f s (min %.3f) = %.0f GFLOP/s (126.2 GFLOP)\n", plain_median,
              plain_min, 126.2 / plain_median);
  std::printf("  speed-up %.2fx of the medians, %.2fx of the fastest runs; peak RSS %.0f MiB (both detectors loaded)\n",
              plain_median / fast_median, plain_min / fast_min, usage.ru_maxrss / 1024.0);
  return 0;
}
