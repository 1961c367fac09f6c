// Internal: the dense part of the network (DLA-34 backbone, DLAUp neck, heatmap head) as one
// chain of oneDNN primitives and the engine's own Winograd convolutions (winograd.h) in a blocked
// layout (nChw16c with AVX-512, nChw8c without), built for one image of one input size from the
// BatchNorm-folded weights. What it gains over layer-by-layer convolutions: Winograd for the
// stride-1 3x3 convolutions (and most stride-2 ones), ReLU and residual additions fused into
// the convolutions (and the heatmap head's 1x1 into its 3x3 where the engine's Winograd runs
// it), channel concatenations never built (a convolution of a concatenation is the sum of
// convolutions of its parts), and buffers allocated once, shared by tensors whose lifetimes do
// not overlap.
//
// Module names are the official state_dict's ("backbone.level3.tree1.tree2.conv1", ...).
// oneDNN primitives keep the thread count they were created with: build and run a graph under
// the same count (see ThreadScope).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "monolss/nn/detect/convolution_algorithm.h"
#include "monolss/nn/detect/internal/network_weights.h"

namespace monolss::detect {

struct DenseMaps {
  std::vector<float> level5;   // (512,H/32,W/32), the last backbone level (a parity tap)
  std::vector<float> feature;  // (64,H/4,W/4), the neck's output
  std::vector<float> heatmap;  // (3,H/4,W/4) logits: Pedestrian, Car, Cyclist
  int64_t height = 0, width = 0;  // of the feature and heatmap
};

struct GraphOptions {
  ConvolutionAlgorithm convolutions = ConvolutionAlgorithm::kAuto;
  VectorIsa winograd_isa = VectorIsa::kAvx512;
  // The engine's Winograd tile: 0, F(6x6,3x3) on the layers where it keeps the parity
  // tolerances and F(4x4,3x3) elsewhere; 4 or 6, that tile on every layer (for measurements).
  int winograd_tile = 0;
};

// One step of the graph as it ran once on its own (DenseGraph::Profile).
struct StepProfile {
  std::string name;       // the module ("backbone.level2.tree1.conv2"), or what the step does
  std::string algorithm;  // "winograd f4 avx2 (own)", "direct jit:avx2", "reorder", ...
  double macs = 0;        // multiply-accumulates of the layer as a direct convolution
  double milliseconds = 0;
};

class DenseGraph {
 public:
  // Asks `weights` for every layer of the dense part. With ConvolutionAlgorithm::kFastest,
  // times the candidates of every stride-1 3x3 layer (a few runs each) and keeps the faster.
  DenseGraph(NetworkWeights& weights, int64_t height, int64_t width, const GraphOptions& options);
  ~DenseGraph();
  DenseGraph(const DenseGraph&) = delete;
  DenseGraph& operator=(const DenseGraph&) = delete;

  // `image`: (3,H,W) NCHW floats of the size the graph was built for. The maps are the graph's,
  // valid until its next run.
  const DenseMaps& Run(const float* image);
  // Runs every step once more on its own after a whole run, timing each.
  std::vector<StepProfile> Profile(const float* image);

  struct Graph;

 private:
  std::unique_ptr<Graph> graph_;
};

}  // namespace monolss::detect
