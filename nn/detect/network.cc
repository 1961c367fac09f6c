#include "monolss/nn/detect/internal/network.h"

#include <utility>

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

Network::Network(torchio::TorchFile file, const std::string& source, int64_t height, int64_t width,
                 const GraphOptions& options) {
  NetworkWeights weights(std::move(file), source);
  graph_ = std::make_unique<DenseGraph>(weights, height, width, options);
  box_heads_ = std::make_unique<BoxHeads>(weights);
  // The RoI heads' 3x3 convs on the engine's Winograd wherever its kernels run the graph's.
  const bool own = options.convolutions == ConvolutionAlgorithm::kAuto ||
                   options.convolutions == ConvolutionAlgorithm::kOwnWinograd ||
                   options.convolutions == ConvolutionAlgorithm::kFastest;
  const VectorIsa roi_isa = own ? BestVectorIsa(16, options.winograd_isa) : VectorIsa::kPortable;
  roi_heads_ = std::make_unique<RoiHeads>(weights, roi_isa);
  ExpectUnusedTensors(weights);
  weights.Check();
}

Network::~Network() = default;

}  // namespace monolss::detect
