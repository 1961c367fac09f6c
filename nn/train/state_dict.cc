#include "monolss/nn/train/internal/state_dict.h"

#include <map>

#include "monolss/core/error.h"
#include "monolss/nn/torchio/torch_file_writer.h"
#include "monolss/nn/train/internal/torch_tensors.h"

namespace monolss::train {

using torchio::pickle::Value;

torchio::pickle::ValuePtr NewValue(Value::Kind kind) {
  auto v = std::make_shared<Value>();
  v->kind = kind;
  return v;
}

torchio::pickle::ValuePtr Str(const std::string& s) {
  auto v = NewValue(Value::Kind::kString);
  v->s = s;
  return v;
}

torchio::pickle::ValuePtr IntValue(int64_t i) {
  auto v = NewValue(Value::Kind::kInt);
  v->i = i;
  return v;
}

namespace {

torchio::pickle::DType FromTorch(torch::Dtype dtype) {
  switch (dtype) {
    case torch::kFloat64: return torchio::pickle::DType::kFloat64;
    case torch::kInt64: return torchio::pickle::DType::kInt64;
    case torch::kInt32: return torchio::pickle::DType::kInt32;
    case torch::kUInt8: return torchio::pickle::DType::kUInt8;
    case torch::kBool: return torchio::pickle::DType::kBool;
    default: return torchio::pickle::DType::kFloat32;
  }
}

}  // namespace

void LoadStateDict(torch::nn::Module& module, const torchio::TorchFile& file, const std::string& source) {
  std::map<std::string, torch::Tensor> targets;
  for (const auto& item : module.named_parameters(true)) targets[item.key()] = item.value();
  for (const auto& item : module.named_buffers(true)) targets[item.key()] = item.value();

  train::TorchTensors tensors(file);
  torchio::StateDictMismatch mismatch;
  std::map<std::string, torch::Tensor> found;
  for (const auto& [name, ref] : torchio::StateDictTensors(file, source)) {
    auto it = targets.find(name);
    if (it == targets.end()) {
      mismatch.unexpected.push_back(name);
      continue;
    }
    const torch::Tensor t = tensors.Get(ref);
    if (t.sizes() != it->second.sizes()) {
      mismatch.mis_shaped.push_back(torchio::DescribeShape(name, t.sizes().vec()));
      continue;
    }
    found[name] = t;
  }
  for (const auto& [name, target] : targets) {
    if (!found.count(name)) mismatch.missing.push_back(name);
  }
  if (!mismatch.Empty()) {
    throw Error(source + ": the checkpoint does not match the MonoLSS network:" + mismatch.Describe());
  }
  torch::NoGradGuard no_grad;
  for (auto& [name, target] : targets) target.copy_(found.at(name).to(target.dtype()));
}

torchio::pickle::ValuePtr TensorValue(const torch::Tensor& tensor, std::map<std::string, torchio::TorchStorage>* storages) {
  const torch::Tensor t = tensor.detach().contiguous().cpu();
  const std::string key = std::to_string(storages->size());
  torchio::TorchStorage& st = (*storages)[key];
  st.dtype = FromTorch(t.scalar_type());
  st.numel = t.numel();
  st.bytes.assign(static_cast<const char*>(t.data_ptr()), t.numel() * t.element_size());
  auto v = NewValue(Value::Kind::kTensor);
  v->tensor.storage_key = key;
  v->tensor.dtype = st.dtype;
  v->tensor.sizes = t.sizes().vec();
  v->tensor.strides = t.strides().vec();
  return v;
}

torchio::pickle::ValuePtr ModelStateValue(torch::nn::Module& module, std::map<std::string, torchio::TorchStorage>* storages) {
  auto state = NewValue(Value::Kind::kDict);
  auto metadata = NewValue(Value::Kind::kDict);
  for (const auto& item : module.named_modules("", /*include_self=*/true)) {
    const std::string& prefix = item.key();
    torch::nn::Module& m = *item.value();
    auto version = NewValue(Value::Kind::kDict);
    const bool batch_norm = dynamic_cast<torch::nn::BatchNorm2dImpl*>(&m) != nullptr;
    version->dict.emplace_back(Str("version"), IntValue(batch_norm ? 2 : 1));
    metadata->dict.emplace_back(Str(prefix), version);
    std::vector<std::pair<std::string, torch::Tensor>> own;
    for (const auto& p : m.named_parameters(false)) own.emplace_back(p.key(), p.value());
    for (const auto& b : m.named_buffers(false)) own.emplace_back(b.key(), b.value());
    for (const auto& [name, tensor] : own) {
      state->dict.emplace_back(Str(prefix.empty() ? name : prefix + "." + name), TensorValue(tensor, storages));
    }
  }
  state->attributes["_metadata"] = metadata;
  return state;
}

void SaveCheckpoint(torch::nn::Module& module, int64_t epoch, const std::string& path) {
  std::map<std::string, torchio::TorchStorage> storages;
  auto root = NewValue(Value::Kind::kDict);
  root->dict.emplace_back(Str("epoch"), IntValue(epoch));
  root->dict.emplace_back(Str("model_state"), ModelStateValue(module, &storages));
  torchio::WriteTorchFile(path, root, storages);
}

}  // namespace monolss::train
