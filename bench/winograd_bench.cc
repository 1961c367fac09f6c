// The engine's Winograd convolution on every 3x3 layer shape of the network, alone:
// milliseconds (median of the runs) and direct-equivalent GMAC/s per layer, on random weights
// and activations, with F4, F6 and F4 with its 3x3 kernels kept (WinogradWeights::kKernels);
// then its direct convolution of the two full-resolution layers. For tuning
// the kernels; `monolss_detect_bench --layers 1` times them in the whole network.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "bench_timing.h"
#include "monolss/nn/detect/internal/stem_conv.h"
#include "monolss/nn/detect/internal/winograd.h"
#include "monolss/nn/detect/internal/winograd_layers.h"

namespace {

using monolss::detect::VectorIsa;

std::vector<float> Random(size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 9, threads = 2;
  VectorIsa cap = VectorIsa::kAvx512;
  for (int i = 1; i < argc; i += 2) {
    const std::string flag = argv[i], value = i + 1 < argc ? argv[i + 1] : "";
    if (flag == "--runs") {
      runs = std::atoi(value.c_str());
    } else if (flag == "--threads") {
      threads = std::atoi(value.c_str());
    } else if (flag == "--winograd-isa" && (value == "avx512" || value == "avx2" || value == "portable")) {
      cap = value == "portable" ? VectorIsa::kPortable : value == "avx2" ? VectorIsa::kAvx2 : VectorIsa::kAvx512;
    } else {
      std::fprintf(stderr, "usage: %s [--runs N] [--threads N] [--winograd-isa avx512|avx2|portable]\n", argv[0]);
      return 2;
    }
  }
  if (runs < 1 || threads < 1 || argc % 2 == 0) {
    std::fprintf(stderr, "every option takes a value; --runs and --threads must be at least 1\n");
    return 2;
  }
  omp_set_num_threads(threads);  // a benchmark's own process
  const VectorIsa isa = monolss::detect::BestVectorIsa(16, cap);
  const int block = isa == VectorIsa::kAvx512 ? 16 : 8;
  std::printf("Winograd F(4x4,3x3), F(6x6,3x3) and F4 with its kernels kept in turn, %s path, %d threads, median of %d "
              "runs each\n",
              monolss::detect::VectorIsaName(isa), threads, runs);
  std::printf("  %-24s %5s %9s %9s %9s %9s %7s %9s %7s\n", "layer", "count", "F4 ms", "GMAC/s", "F6 ms", "GMAC/s",
              "F6/F4", "kept ms", "kept/F4");
  std::mt19937 rng(7);
  double total[3] = {0, 0, 0}, weight_bytes[3] = {0, 0, 0};
  for (const monolss::detect::WinogradLayerShape& layer : monolss::detect::NetworkWinogradLayers()) {
    int64_t in = 0;
    for (const int64_t c : layer.inputs) in += c;
    const auto weight = Random(layer.out * in * 9, rng), bias = Random(layer.out, rng);
    std::vector<std::vector<float>> inputs;
    std::vector<const float*> pointers;
    for (const int64_t c : layer.inputs) {
      inputs.push_back(Random(c * layer.height * layer.width, rng));
      pointers.push_back(inputs.back().data());
    }
    std::vector<float> out(layer.out * layer.height * layer.width);
    monolss::detect::WinogradConv f4(weight, bias, layer.out, in, layer.height, layer.width, block, isa, 4);
    monolss::detect::WinogradConv f6(weight, bias, layer.out, in, layer.height, layer.width, block, isa, 6);
    monolss::detect::WinogradConv kept(weight, bias, layer.out, in, layer.height, layer.width, block, isa, 4, 1,
                                       monolss::detect::WinogradWeights::kKernels);
    monolss::detect::WinogradConv* convs[3] = {&f4, &f6, &kept};
    std::vector<double> ms[3];
    for (int r = 0; r < runs + 1; ++r) {  // the first round warms up
      for (int t = 0; t < 3; ++t) {
        const auto start = std::chrono::steady_clock::now();
        convs[t]->Run(pointers, layer.inputs, nullptr, out.data(), true);
        if (r > 0) ms[t].push_back(1e3 * monolss::bench::Seconds(start));
      }
    }
    const double macs = static_cast<double>(layer.out) * in * 9 * layer.height * layer.width;
    const double m4 = monolss::bench::Median(ms[0]), m6 = monolss::bench::Median(ms[1]);
    const double mk = monolss::bench::Median(ms[2]);
    std::printf("  %-24s %5d %9.2f %9.1f %9.2f %9.1f %7.2f %9.2f %7.2f\n", layer.name, layer.count, m4,
                macs / m4 / 1e6, m6, macs / m6 / 1e6, m6 / m4, mk, mk / m4);
    for (int t = 0; t < 3; ++t) {
      total[t] += monolss::bench::Median(ms[t]) * layer.count;
      weight_bytes[t] += static_cast<double>(convs[t]->weight_bytes()) * layer.count;
    }
  }
  std::printf("  all layers of the network: F4 %.1f ms, F6 %.1f ms, F4 kept %.1f ms; weights %.0f, %.0f, %.0f MB\n",
              total[0], total[1], total[2], weight_bytes[0] / 1e6, weight_bytes[1] / 1e6, weight_bytes[2] / 1e6);

  // The stride-2 Winograd (F(4,2) on the four phases) on the network's stride-2 3x3 layers
  // (oneDNN's direct convolution is timed beside it in `monolss_detect_bench --layers 1`).
  std::printf("stride-2 Winograd, %s path\n  %-24s %9s %9s\n", monolss::detect::VectorIsaName(isa), "layer", "ms",
              "GMAC/s");
  for (const monolss::detect::WinogradLayerShape& layer : monolss::detect::NetworkStrideTwoLayers()) {
    const int64_t in = layer.inputs[0], oh = layer.height / 2, ow = layer.width / 2;
    const auto weight = Random(layer.out * in * 9, rng), bias = Random(layer.out, rng);
    const auto input = Random(in * layer.height * layer.width, rng);
    std::vector<float> out(layer.out * oh * ow);
    monolss::detect::WinogradConv conv(weight, bias, layer.out, in, layer.height, layer.width, block, isa, 4, 2);
    std::vector<double> ms;
    for (int r = 0; r < runs + 1; ++r) {
      const auto start = std::chrono::steady_clock::now();
      conv.Run({input.data()}, layer.inputs, nullptr, out.data(), true);
      if (r > 0) ms.push_back(1e3 * monolss::bench::Seconds(start));
    }
    const double m = monolss::bench::Median(ms), macs = static_cast<double>(layer.out) * in * 9 * oh * ow;
    std::printf("  %-24s %9.2f %9.1f\n", layer.name, m, macs / m / 1e6);
  }

  // The direct convolution of the full-resolution layers: backbone.base_layer (7x7, 3 -> 16
  // from the plain image) and backbone.level0 (3x3, 16 -> 16 in the blocked layout), 384 x 1280.
  struct Direct {
    const char* what;
    int64_t in;
    int kernel, input_block;
  };
  const int64_t height = 384, width = 1280;
  for (const Direct& d : {Direct{"backbone.base_layer, 7x7, 3 -> 16", 3, 7, 1},
                          Direct{"backbone.level0, 3x3, 16 -> 16", 16, 3, block}}) {
    const int64_t taps = int64_t{d.kernel} * d.kernel;
    const auto weight = Random(16 * d.in * taps, rng), bias = Random(16, rng);
    const auto input = Random(d.in * height * width, rng);
    std::vector<float> out(16 * height * width);
    const monolss::detect::StemConv conv(weight, bias, 16, d.in, d.kernel, height, width, block, isa, d.input_block);
    std::vector<double> ms;
    for (int r = 0; r < runs + 1; ++r) {
      const auto start = std::chrono::steady_clock::now();
      conv.Run(input.data(), out.data(), true);
      if (r > 0) ms.push_back(1e3 * monolss::bench::Seconds(start));
    }
    const double m = monolss::bench::Median(ms);
    std::printf("direct convolution (%s at 384 x 1280): %.2f ms, %.1f GMAC/s\n", d.what, m,
                16.0 * d.in * taps * height * width / m / 1e6);
  }
  return 0;
}
