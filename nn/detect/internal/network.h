// Internal: the MonoLSS network for inference, without LibTorch: the weights of a checkpoint
// (BatchNorm folded), the dense part as a oneDNN graph for one image of the input size, the
// 2D-box heads at the peaks and the six 3D heads. Its parts are the parity taps of the official
// implementation's forward; Detector strings them together. The checkpoint's tensors are not
// kept: each lives on only in the layout its primitive reads.
//
// Not thread-safe: one caller at a time (Detector serialises).
#pragma once

#include <memory>
#include <string>

#include "monolss/nn/detect/internal/dense_graph.h"
#include "monolss/nn/detect/internal/heads.h"
#include "monolss/nn/detect/internal/network_weights.h"
#include "monolss/nn/torchio/torch_file.h"

namespace monolss::detect {

class Network {
 public:
  // Takes and checks every tensor of the checkpoint (throws monolss::Error listing what does
  // not fit) and builds the dense graph for one image of height x width.
  Network(torchio::TorchFile file, const std::string& source, int64_t height, int64_t width,
          const GraphOptions& options = {});
  ~Network();

  // `image`: (3, height, width) NCHW, normalised. The maps are valid until the next call.
  const DenseMaps& Dense(const float* image) { return graph_->Run(image); }
  std::vector<StepProfile> ProfileDense(const float* image) { return graph_->Profile(image); }
  const BoxHeads& box_heads() const { return *box_heads_; }
  const RoiHeads& roi_heads() const { return *roi_heads_; }

 private:
  std::unique_ptr<DenseGraph> graph_;
  std::unique_ptr<BoxHeads> box_heads_;
  std::unique_ptr<RoiHeads> roi_heads_;
};

}  // namespace monolss::detect
