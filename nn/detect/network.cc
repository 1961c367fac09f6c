#include "nn/detect/internal/network.h"

namespace monolss::detect {
namespace {

// Tensors of official checkpoints that inference never runs: the ImageNet classifier, the
// auxiliary depth heads (att_depth*, not used by the official forward either), mean_size.
void ExpectUnusedTensors(NetworkWeights& weights) {
  weights.Expect("backbone.fc.weight", {1000, 512, 1, 1});
  weights.Expect("backbone.fc.bias", {1000});
  for (const char* head : {"att_depth", "att_depth_uncer"}) {
    const std::string h = head;
    weights.Expect(h + ".0.weight", {256, 69, 3, 3});
    weights.Expect(h + ".0.bias", {256});
    weights.Expect(h + ".2.weight", {1, 256, 1, 1});
    weights.Expect(h + ".2.bias", {1});
  }
  weights.Expect("mean_size", {3, 3});
}

}  // namespace

Network::Network(const torchio::TorchFile& file, const std::string& source, int64_t batch, int64_t height,
                 int64_t width, bool winograd)
    : weights_(std::make_unique<NetworkWeights>(file, source)), winograd_(winograd) {
  graph_ = std::make_unique<DenseGraph>(*weights_, batch, height, width, winograd);
  box_heads_ = std::make_unique<BoxHeads>(*weights_);
  roi_heads_ = std::make_unique<RoiHeads>(*weights_);
  ExpectUnusedTensors(*weights_);
  weights_->Check();
}

Network::~Network() = default;

DenseMaps Network::Dense(const float* input, int64_t batch, int64_t height, int64_t width) {
  if (!graph_->Accepts(batch, height, width)) {
    graph_.reset();  // its buffers go before the new graph takes its own
    graph_ = std::make_unique<DenseGraph>(*weights_, batch, height, width, winograd_);
  }
  return graph_->Run(input);
}

}  // namespace monolss::detect
