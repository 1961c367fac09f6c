// Synthetic scene speed on one core: scene drawing with labels, rendering, PNG encoding, each
// timed over --frames frames (median of --runs runs). Target (issue 4): >= 50 frames/s for the
// whole frame at 1242x375.
//   monolss_synth_bench [--frames N] [--runs N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/bench_timing.h"

#include "monolss/core/kitti_label.h"
#include "monolss/core/png_encoder.h"
#include "monolss/core/synth/synth_render.h"
#include "monolss/core/synth/synth_scene.h"

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

using monolss::bench::Median;

}  // namespace

int main(int argc, char** argv) {
  int frames = 50, runs = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--frames") frames = std::atoi(argv[i + 1]);
    if (flag == "--runs") runs = std::atoi(argv[i + 1]);
  }
  monolss::synth::SynthSceneOptions options;
  options.width = 1242;
  options.height = 375;
  std::vector<double> scene_s, render_s, png_s, labels_s;
  size_t bytes = 0;
  for (int r = 0; r < runs; ++r) {
    double scene_t = 0, render_t = 0, png_t = 0, labels_t = 0;
    for (int f = 0; f < frames; ++f) {
      const auto t0 = Clock::now();
      const monolss::synth::SynthScene scene = monolss::synth::GenerateScene(7, f, options);
      const auto t1 = Clock::now();
      const cv::Mat image = monolss::synth::RenderScene(scene);
      const auto t2 = Clock::now();
      const std::string png = monolss::EncodePngFast(image);
      const auto t3 = Clock::now();
      std::string text;
      for (const auto& l : scene.labels) text += monolss::FormatLabelLine(l) + "\n";
      const auto t4 = Clock::now();
      bytes += png.size() + text.size();
      scene_t += Seconds(t0, t1);
      render_t += Seconds(t1, t2);
      png_t += Seconds(t2, t3);
      labels_t += Seconds(t3, t4);
    }
    scene_s.push_back(scene_t / frames * 1e3);
    render_s.push_back(render_t / frames * 1e3);
    png_s.push_back(png_t / frames * 1e3);
    labels_s.push_back(labels_t / frames * 1e3);
  }
  const double total = Median(scene_s) + Median(render_s) + Median(png_s) + Median(labels_s);
  std::printf("per frame (ms, median of %d runs of %d frames, one core, 1242x375):\n", runs, frames);
  std::printf("  scene + visibility labels %.2f\n  render %.2f\n  png encode %.2f\n  label text %.3f\n",
              Median(scene_s), Median(render_s), Median(png_s), Median(labels_s));
  std::printf("  total %.2f ms -> %.1f frames/s (%zu bytes written per run on average)\n", total,
              1e3 / total, bytes / runs);
  return 0;
}
