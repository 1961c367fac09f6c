// Training throughput: forward + backward + Adam step on a batch of real KITTI frames (the
// fixture's 000000 and 000003) at the official 1280x384, train-mode BatchNorm, the official
// losses with LSS on; median of --runs steps after one warm-up step, with --threads threads.
// Printed next to the eager inference rate of the same network (eval mode, batch 1), measured
// in the same process.
//   monolss_train_bench --kitti-root ROOT [--runs 5] [--threads 2] [--batch 2] [--width 1280 --height 384]
#include <malloc.h>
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
#include "monolss/core/kitti_root.h"
#include "monolss/nn/train/internal/detect_net.h"
#include "monolss/nn/train/internal/losses.h"
#include "monolss/nn/train/internal/official_init.h"
#include "monolss/nn/train/internal/train_batch.h"
#include "monolss/nn/train/internal/train_checkpoint.h"

using monolss::bench::Median;
using monolss::bench::Seconds;

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
  std::string kitti_root;
  int runs = 5, threads = 2, batch = 2, width = 1280, height = 384;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--kitti-root") kitti_root = argv[i + 1];
    if (flag == "--runs") runs = std::atoi(argv[i + 1]);
    if (flag == "--threads") threads = std::atoi(argv[i + 1]);
    if (flag == "--batch") batch = std::atoi(argv[i + 1]);
    if (flag == "--width") width = std::atoi(argv[i + 1]);
    if (flag == "--height") height = std::atoi(argv[i + 1]);
  }
  if (kitti_root.empty() || runs < 1 || batch < 1) {
    std::fprintf(stderr, "usage: %s --kitti-root ROOT [--runs N] [--threads N] [--batch N] [--width W --height H]\n", argv[0]);
    return 2;
  }
  torch::set_num_threads(threads);
  const monolss::KittiRoot root(kitti_root);
  monolss::train::FrameGeometry geometry;
  geometry.input_width = width;
  geometry.input_height = height;
  geometry.targets.out_width = width / 4;
  geometry.targets.out_height = height / 4;
  const std::string ids[2] = {"000000", "000003"};
  std::vector<monolss::train::TrainFrame> frames;
  for (int i = 0; i < batch; ++i) frames.push_back(monolss::train::LoadTrainFrame(root, ids[i % 2], geometry));
  const monolss::train::TrainBatch data = monolss::train::Collate(frames);

  torch::manual_seed(0);
  monolss::train::MonoLssNet net;
  monolss::train::InitializeLikeOfficial(*net);
  auto optimizer = monolss::train::MakeOfficialAdam(*net, 1e-5, 1e-5);  // a small lr keeps the net sane
  monolss::train::LossOptions loss_options;
  loss_options.lss = true;
  const std::array<double, 7> weights = {1, 1, 1, 1, 1, 1, 1};

  std::vector<double> forward_s, backward_s, step_s, total_s, detect_s;
  const cv::Mat image = cv::imread(root.ImagePath("000003"));
  const monolss::Calibration calib = monolss::ReadCalibrationFile(root.CalibPath("000003"));
  monolss::detect::DetectorOptions detect_options;
  detect_options.weights_path = "(in memory)";
  detect_options.input_width = width;
  detect_options.input_height = height;
  for (int r = 0; r <= runs; ++r) {
    net->train();
    const auto t0 = std::chrono::steady_clock::now();
    optimizer->zero_grad();
    const monolss::train::LossTerms terms =
        monolss::train::ComputeLosses(monolss::train::ForwardTrain(*net, data), data, loss_options);
    const torch::Tensor total = terms.Weighted(weights);
    total.item<double>();
    const double f = Seconds(t0);
    const auto t1 = std::chrono::steady_clock::now();
    total.backward();
    const double b = Seconds(t1);
    const auto t2 = std::chrono::steady_clock::now();
    optimizer->step();
    const double s = Seconds(t2);
    net->eval();
    const auto t3 = std::chrono::steady_clock::now();
    monolss::train::DetectWithNetwork(*net, detect_options, {image}, {calib});
    const double d = Seconds(t3);
    if (r == 0) continue;  // warm-up
    forward_s.push_back(f);
    backward_s.push_back(b);
    step_s.push_back(s);
    total_s.push_back(f + b + s);
    detect_s.push_back(d);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double step = Median(total_s);
  std::printf("train step, batch %d at %dx%d, %d threads, median of %d: %.3f s (forward %.3f, backward %.3f, "
              "Adam %.3f) = %.3f images/s\n",
              batch, width, height, threads, runs, step, Median(forward_s), Median(backward_s), Median(step_s),
              batch / step);
  std::printf("eager inference (same network, eval mode, batch 1): %.3f s = %.3f images/s\n", Median(detect_s),
              1 / Median(detect_s));
  std::printf("peak RSS %.2f GB\n", usage.ru_maxrss / 1048576.0);
  return 0;
}
