#include "nn/detect/internal/network_weights.h"

#include <cmath>
#include <set>

#include "core/error.h"

namespace monolss::detect {

struct NetworkWeights::Source {
  const torchio::TorchFile& file;
  std::string name;
  std::map<std::string, torchio::pickle::TensorRef> tensors;
  std::set<std::string> taken;
};

NetworkWeights::NetworkWeights(const torchio::TorchFile& file, const std::string& source)
    : source_(std::make_unique<Source>(Source{file, source, {}, {}})) {
  for (auto& [name, ref] : torchio::StateDictTensors(file, source)) source_->tensors[name] = ref;
}

NetworkWeights::~NetworkWeights() = default;

std::vector<float> NetworkWeights::Take(const std::string& name, const std::vector<int64_t>& shape) {
  int64_t numel = 1;
  for (int64_t s : shape) numel *= s;
  if (!source_) throw std::logic_error("NetworkWeights: " + name + " was not read before Check()");
  source_->taken.insert(name);
  const auto it = source_->tensors.find(name);
  if (it == source_->tensors.end()) {
    mismatch_.missing.push_back(name);
    return std::vector<float>(numel, 0.f);
  }
  if (it->second.sizes != shape) {
    mismatch_.mis_shaped.push_back(torchio::DescribeShape(name, it->second.sizes));
    return std::vector<float>(numel, 0.f);
  }
  return torchio::TensorAsFloats(source_->file, it->second);
}

void NetworkWeights::Expect(const std::string& name, const std::vector<int64_t>& shape) {
  Take(name, shape);
}

const ConvLayer& NetworkWeights::Conv(const std::string& conv, const std::string& bn, int64_t out,
                                      int64_t in, int64_t kernel, int64_t stride, bool bias) {
  if (const auto it = convs_.find(conv); it != convs_.end()) return it->second;
  ConvLayer layer;
  layer.out_channels = out, layer.in_channels = in, layer.kernel = kernel, layer.stride = stride;
  layer.padding = kernel / 2;
  layer.weight = Take(conv + ".weight", {out, in, kernel, kernel});
  layer.bias = bias ? Take(conv + ".bias", {out}) : std::vector<float>(out, 0.f);
  if (!bn.empty()) {
    const std::vector<float> gamma = Take(bn + ".weight", {out}), beta = Take(bn + ".bias", {out});
    const std::vector<float> mean = Take(bn + ".running_mean", {out});
    const std::vector<float> var = Take(bn + ".running_var", {out});
    Expect(bn + ".num_batches_tracked", {});
    const int64_t per_output = in * kernel * kernel;
    for (int64_t o = 0; o < out; ++o) {
      const double scale = static_cast<double>(gamma[o]) / std::sqrt(static_cast<double>(var[o]) + 1e-5);
      for (int64_t i = 0; i < per_output; ++i) {
        float& w = layer.weight[o * per_output + i];
        w = static_cast<float>(static_cast<double>(w) * scale);
      }
      layer.bias[o] = static_cast<float>((static_cast<double>(layer.bias[o]) - mean[o]) * scale + beta[o]);
    }
  }
  return convs_.emplace(conv, std::move(layer)).first->second;
}

const std::vector<float>& NetworkWeights::Depthwise(const std::string& name, int64_t channels,
                                                    int64_t kernel) {
  if (const auto it = depthwise_.find(name); it != depthwise_.end()) return it->second;
  return depthwise_.emplace(name, Take(name + ".weight", {channels, 1, kernel, kernel})).first->second;
}

void NetworkWeights::Check() {
  if (!source_) return;
  for (const auto& [name, ref] : source_->tensors) {
    if (!source_->taken.count(name)) mismatch_.unexpected.push_back(name);
  }
  const std::string source = source_->name;
  source_.reset();
  if (!mismatch_.Empty()) {
    throw Error(source + ": the checkpoint does not match the MonoLSS network:" + mismatch_.Describe());
  }
}

}  // namespace monolss::detect
