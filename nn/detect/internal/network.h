// Internal: the MonoLSS network for inference, without LibTorch: the weights of a checkpoint
// (BatchNorm folded), the dense part as a oneDNN graph (rebuilt when the input shape changes),
// the 2D-box heads at the peaks and the six 3D heads. Its parts are the parity taps of the
// official implementation's forward; Detector strings them together.
//
// Not thread-safe: one caller at a time (Detector serialises).
#pragma once

#include <memory>
#include <string>

#include "nn/detect/internal/dense_graph.h"
#include "nn/detect/internal/heads.h"
#include "nn/detect/internal/network_weights.h"
#include "nn/torchio/torch_file.h"

namespace monolss::detect {

class Network {
 public:
  // Reads and checks every tensor of the checkpoint (throws monolss::Error listing what does
  // not fit) and builds the dense graph for (batch, height, width).
  Network(const torchio::TorchFile& file, const std::string& source, int64_t batch, int64_t height,
          int64_t width, bool winograd = true);
  ~Network();

  // `input`: (batch, 3, height, width) NCHW.
  DenseMaps Dense(const float* input, int64_t batch, int64_t height, int64_t width);
  const BoxHeads& box_heads() const { return *box_heads_; }
  const RoiHeads& roi_heads() const { return *roi_heads_; }

 private:
  std::unique_ptr<NetworkWeights> weights_;
  std::unique_ptr<DenseGraph> graph_;
  std::unique_ptr<BoxHeads> box_heads_;
  std::unique_ptr<RoiHeads> roi_heads_;
  bool winograd_;
};

}  // namespace monolss::detect
