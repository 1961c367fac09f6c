// Detection speed: one 1242x375 KITTI image (preprocessing, network, decoding) on CPU,
// median of --runs runs after warm-up, with --threads threads.
//   monolss_detect_bench --weights CHECKPOINT --image PNG --calib TXT [--runs 10] [--threads 2]
//                        [--threshold 0.2] [--convolutions auto|fastest|winograd|onednn-winograd|direct]
//                        [--winograd-isa avx512|avx2|portable] [--layers 1]
// The optimised path runs the RoI stage only on peaks that reach the threshold: the fixture
// checkpoint (a near-untrained net) has none at the official 0.2, so --threshold 0 (all 50 RoIs)
// gives the worst case.
// Timed interleaved, so that machine noise hits all alike: the torch-free Detector (the oneDNN
// engine with the engine's Winograd, as --convolutions asks), the same Detector with oneDNN's
// direct convolutions only, and the eager LibTorch network of training (NCHW, unfused
// BatchNorm, the dense 2D heads, LibTorch's layer-by-layer convolutions), which is also the
// second reference of the parity tests. bench/official_speed.py times the official code.
// --layers 1 then lists every step of the dense graph once: algorithm, milliseconds, GMAC/s
// (direct-convolution multiply-accumulates per second) and share of the whole.
// Targets (issue 24): the Detector >= 3.5x the eager LibTorch run and >= 3x the official code
// at its best on AVX2 and on AVX-512. All run on glibc's default allocator: this program never
// calls mallopt; the engine allocates its buffers once and does not depend on it.
// FLOP counts: the full dense network is ~126.2 GFLOP; the optimised path skips the dense
// offset_2d/size_2d heads (2 x 9.09 GFLOP, evaluated at the 50 peaks instead), ~108.0 GFLOP, and
// its Winograd convolutions do fewer multiplications, so its GFLOP/s is "direct-convolution
// equivalent".
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/bench_timing.h"
#include "monolss/core/calibration.h"
#include "monolss/nn/detect/detector.h"
#include "monolss/nn/detect/internal/network.h"
#include "monolss/nn/detect/internal/thread_scope.h"
#include "monolss/nn/detect/preprocess.h"
#include "monolss/nn/torchio/torch_file.h"
#include "monolss/nn/train/internal/detect_net.h"
#include "monolss/nn/train/internal/state_dict.h"

namespace {

using monolss::detect::ConvolutionAlgorithm;
using monolss::detect::VectorIsa;

double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

// Every step of the dense graph, timed once on its own after a whole run.
void ListLayers(const monolss::detect::DetectorOptions& options, const cv::Mat& bgr) {
  const monolss::detect::ThreadScope threads(options.num_threads);
  monolss::detect::Network network(monolss::torchio::ReadTorchFile(options.weights_path), options.weights_path,
                                   options.input_height, options.input_width,
                                   {options.convolutions, options.winograd_isa});
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  const auto input = monolss::detect::PreprocessForTest(rgb, options.input_width, options.input_height);
  network.ProfileDense(input.chw.data());  // warm
  const std::vector<monolss::detect::StepProfile> steps = network.ProfileDense(input.chw.data());
  double total = 0, total_macs = 0;
  for (const auto& s : steps) total += s.milliseconds, total_macs += s.macs;
  std::printf("\nthe dense graph, step by step (%zu steps, %.1f ms in all, %.1f GMAC):\n", steps.size(), total,
              total_macs / 1e9);
  std::printf("  %-44s %-30s %8s %8s %6s\n", "step", "algorithm", "ms", "GMAC/s", "share");
  std::map<std::string, std::pair<double, double>> by_algorithm;  // ms, macs
  for (const auto& s : steps) {
    std::printf("  %-44s %-30s %8.2f %8.1f %5.1f%%\n", s.name.c_str(), s.algorithm.c_str(), s.milliseconds,
                s.macs > 0 ? s.macs / s.milliseconds / 1e6 : 0.0, 100 * s.milliseconds / total);
    by_algorithm[s.algorithm].first += s.milliseconds;
    by_algorithm[s.algorithm].second += s.macs;
  }
  std::printf("by algorithm:\n");
  for (const auto& [algorithm, t] : by_algorithm) {
    std::printf("  %-30s %8.1f ms %5.1f%%  %8.1f GMAC/s\n", algorithm.c_str(), t.first, 100 * t.first / total,
                t.second > 0 ? t.second / t.first / 1e6 : 0.0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string weights, image_path, calib_path, convolutions = "auto", isa = "avx512";
  int runs = 10, threads = 2, layers = 0;
  double threshold = 0.2;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--weights") weights = argv[i + 1];
    if (flag == "--image") image_path = argv[i + 1];
    if (flag == "--calib") calib_path = argv[i + 1];
    if (flag == "--runs") runs = std::atoi(argv[i + 1]);
    if (flag == "--threads") threads = std::atoi(argv[i + 1]);
    if (flag == "--threshold") threshold = std::atof(argv[i + 1]);
    if (flag == "--convolutions") convolutions = argv[i + 1];
    if (flag == "--winograd-isa") isa = argv[i + 1];
    if (flag == "--layers") layers = std::atoi(argv[i + 1]);
  }
  std::map<std::string, ConvolutionAlgorithm> algorithms;
  for (const auto& [name, algorithm] : monolss::detect::kConvolutionAlgorithmNames) algorithms[name] = algorithm;
  std::map<std::string, VectorIsa> caps;
  for (const auto& [name, cap] : monolss::detect::kVectorIsaNames) caps[name] = cap;
  if (weights.empty() || image_path.empty() || calib_path.empty() || !algorithms.count(convolutions) ||
      !caps.count(isa)) {
    std::fprintf(stderr,
                 "usage: %s --weights F --image PNG --calib TXT [--runs N] [--threads N] [--threshold T]\n"
                 "          [--convolutions auto|fastest|winograd|onednn-winograd|direct] [--winograd-isa avx512|avx2|portable]"
                 " [--layers 1]\n",
                 argv[0]);
    return 2;
  }
  const cv::Mat image = cv::imread(image_path);
  const monolss::Calibration calib = monolss::ReadCalibrationFile(calib_path);
  monolss::detect::DetectorOptions options;
  options.weights_path = weights;
  options.num_threads = threads;
  options.score_threshold = threshold;
  options.convolutions = algorithms.at(convolutions);
  options.winograd_isa = caps.at(isa);
  auto start = std::chrono::steady_clock::now();
  const monolss::detect::Detector optimised(options);
  const double load_seconds = monolss::bench::Seconds(start);
  const double rss_one_detector = PeakRssMiB();
  monolss::detect::DetectorOptions direct_options = options;
  direct_options.convolutions = ConvolutionAlgorithm::kDirect;
  const monolss::detect::Detector direct(direct_options);
  torch::set_num_threads(threads);  // this program's setting, for the LibTorch baseline
  monolss::train::MonoLssNet net;
  monolss::train::LoadStateDict(*net, monolss::torchio::ReadTorchFile(weights), weights);
  net->eval();
  const auto eager = [&] { return monolss::train::DetectWithNetwork(*net, options, {image}, {calib}); };
  size_t detections = 0;
  for (int w = 0; w < 2; ++w) {  // warm-up
    detections = optimised.Detect(image, calib).size();
    direct.Detect(image, calib);
    eager();
  }
  std::vector<double> fast, plain, eager_times;
  for (int r = 0; r < runs; ++r) {
    start = std::chrono::steady_clock::now();
    optimised.Detect(image, calib);
    fast.push_back(monolss::bench::Seconds(start));
    start = std::chrono::steady_clock::now();
    direct.Detect(image, calib);
    plain.push_back(monolss::bench::Seconds(start));
    start = std::chrono::steady_clock::now();
    eager();
    eager_times.push_back(monolss::bench::Seconds(start));
  }
  const double fast_median = monolss::bench::Median(fast), direct_median = monolss::bench::Median(plain);
  const double eager_median = monolss::bench::Median(eager_times);
  const auto min_of = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
  std::printf("threads %d, %d runs each, one %dx%d image, threshold %g (%zu detections):\n", threads, runs,
              image.cols, image.rows, threshold, detections);
  std::printf("  detector (--convolutions %s):  median %.3f s (min %.3f) = %.0f GFLOP/s direct-equivalent; loaded in %.2f s\n",
              convolutions.c_str(), fast_median, min_of(fast), 108.0 / fast_median, load_seconds);
  std::printf("  detector, direct convolutions: median %.3f s (min %.3f)\n", direct_median, min_of(plain));
  std::printf("  eager LibTorch:                median %.3f s (min %.3f) = %.0f GFLOP/s (126.2 GFLOP)\n", eager_median,
              min_of(eager_times), 126.2 / eager_median);
  std::printf("  speed-up over eager LibTorch %.2fx of the medians (%.2fx of the fastest runs); over direct %.2fx\n",
              eager_median / fast_median, min_of(eager_times) / min_of(fast), direct_median / fast_median);
  std::printf("  peak RSS %.0f MiB with the detector alone, %.0f MiB with all three loaded\n", rss_one_detector,
              PeakRssMiB());
  if (layers) ListLayers(options, image);
  return 0;
}
