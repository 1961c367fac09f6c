#include "monolss/nn/detect/internal/network_weights.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "monolss/core/error.h"

namespace monolss::detect {

NetworkWeights::NetworkWeights(torchio::TorchFile file, const std::string& source)
    : file_(std::move(file)), source_(source) {
  for (auto& [name, ref] : torchio::StateDictTensors(file_, source)) {
    ++storage_users_[ref.storage_key];
    untaken_[name] = ref;
  }
}

std::optional<torchio::pickle::TensorRef> NetworkWeights::Claim(const std::string& name,
                                                                const std::vector<int64_t>& shape) {
  const auto it = untaken_.find(name);
  if (it == untaken_.end()) {
    mismatch_.missing.push_back(name);
    return std::nullopt;
  }
  const torchio::pickle::TensorRef ref = it->second;
  untaken_.erase(it);
  if (ref.sizes != shape) {
    mismatch_.mis_shaped.push_back(torchio::DescribeShape(name, ref.sizes));
    Release(ref);
    return std::nullopt;
  }
  return ref;
}

void NetworkWeights::Release(const torchio::pickle::TensorRef& ref) {
  if (--storage_users_[ref.storage_key] == 0) file_.storages.erase(ref.storage_key);
}

std::vector<float> NetworkWeights::Take(const std::string& name, const std::vector<int64_t>& shape) {
  int64_t numel = 1;
  for (int64_t s : shape) numel *= s;
  const std::optional<torchio::pickle::TensorRef> ref = Claim(name, shape);
  if (!ref) return std::vector<float>(numel, 0.f);
  using torchio::pickle::DType;
  if (ref->dtype != DType::kFloat32 && ref->dtype != DType::kFloat64 &&
      ref->dtype != DType::kFloat16 && ref->dtype != DType::kBFloat16) {
    invalid_.push_back(name + " is " + torchio::pickle::DTypeName(ref->dtype) +
                       ", not floating point");
  }
  std::vector<float> values = torchio::TensorAsFloats(file_, *ref);
  Release(*ref);
  RequireFinite(name, values);
  return values;
}

void NetworkWeights::Expect(const std::string& name, const std::vector<int64_t>& shape) {
  if (const auto ref = Claim(name, shape)) Release(*ref);  // checked, never read
}

ConvLayer NetworkWeights::Conv(const std::string& conv, const std::string& bn, int64_t out,
                               int64_t in, int64_t kernel, int64_t stride, bool bias) {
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
    for (int64_t o = 0; o < out; ++o) {
      if (var[o] < 0) {
        invalid_.push_back(bn + ".running_var has a negative variance (" + std::to_string(var[o]) +
                           " at " + std::to_string(o) + ")");
        break;
      }
    }
    const int64_t per_output = in * kernel * kernel;
    for (int64_t o = 0; o < out; ++o) {
      const double scale = static_cast<double>(gamma[o]) / std::sqrt(static_cast<double>(var[o]) + 1e-5);
      for (int64_t i = 0; i < per_output; ++i) {
        float& w = layer.weight[o * per_output + i];
        w = static_cast<float>(static_cast<double>(w) * scale);
      }
      layer.bias[o] = static_cast<float>((static_cast<double>(layer.bias[o]) - mean[o]) * scale + beta[o]);
    }
    RequireFinite(conv + ".weight folded with " + bn, layer.weight);
    RequireFinite(conv + ".bias folded with " + bn, layer.bias);
  }
  return layer;
}

std::vector<float> NetworkWeights::Depthwise(const std::string& name, int64_t channels, int64_t kernel) {
  return Take(name + ".weight", {channels, 1, kernel, kernel});
}

void NetworkWeights::RequireFinite(const std::string& name, const std::vector<float>& values) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      invalid_.push_back(name + " is not finite (" + std::to_string(values[i]) + " at element " +
                         std::to_string(i) + ")");
      return;
    }
  }
}

void NetworkWeights::Check() {
  for (const auto& [name, ref] : untaken_) mismatch_.unexpected.push_back(name);
  untaken_.clear();
  file_.storages.clear();
  if (!mismatch_.Empty()) {
    throw Error(source_ + ": the checkpoint does not match the MonoLSS network:" + mismatch_.Describe());
  }
  if (!invalid_.empty()) {
    std::string what = source_ + ": the checkpoint's weights cannot be used (" +
                       std::to_string(invalid_.size()) + "):";
    for (size_t i = 0; i < std::min<size_t>(invalid_.size(), 10); ++i) what += "\n  " + invalid_[i];
    throw Error(what);
  }
}

}  // namespace monolss::detect
