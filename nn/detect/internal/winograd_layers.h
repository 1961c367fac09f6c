// Internal: every distinct 3x3 convolution of the network at the official 1280x384 input
// (dense_graph.cc), for the Winograd tests and benchmark.
#pragma once

#include <cstdint>
#include <vector>

namespace monolss::detect {

struct WinogradLayerShape {
  std::vector<int64_t> inputs;  // channels of each input (a concatenation)
  int64_t out, height, width;  // the input's height and width
  const char* name;
  int count;  // how many such layers the network has
};

inline const std::vector<WinogradLayerShape>& NetworkWinogradLayers() {
  static const std::vector<WinogradLayerShape> layers = {
      {{16}, 16, 384, 1280, "backbone.level0", 1},
      {{64}, 64, 96, 320, "backbone.level2 blocks", 3},
      {{128}, 128, 48, 160, "backbone.level3 blocks", 7},
      {{256}, 256, 24, 80, "backbone.level4 blocks", 7},
      {{512}, 512, 12, 40, "backbone.level5 blocks", 3},
      {{512}, 256, 12, 40, "ida_0.proj_1", 1},
      {{256, 256}, 256, 24, 80, "ida_0.node_1", 1},
      {{256}, 128, 24, 80, "ida_1.proj", 2},
      {{128, 128}, 128, 48, 160, "ida_1.node", 2},
      {{128}, 64, 48, 160, "ida_2.proj", 3},
      {{64, 64}, 64, 96, 320, "ida_2.node", 3},
      {{64}, 256, 96, 320, "heatmap.0", 1},
  };
  return layers;
}

// The stride-2 ones: the first convolution of each backbone level from 1 on.
inline const std::vector<WinogradLayerShape>& NetworkStrideTwoLayers() {
  static const std::vector<WinogradLayerShape> layers = {
      {{16}, 32, 384, 1280, "backbone.level1", 1},
      {{32}, 64, 192, 640, "backbone.level2 first", 1},
      {{64}, 128, 96, 320, "backbone.level3 first", 1},
      {{128}, 256, 48, 160, "backbone.level4 first", 1},
      {{256}, 512, 24, 80, "backbone.level5 first", 1},
  };
  return layers;
}

}  // namespace monolss::detect
