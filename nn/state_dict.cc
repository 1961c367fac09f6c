#include "nn/state_dict.h"

#include <map>

#include "core/error.h"
#include "nn/torch_tensors.h"

namespace monolss::nn {

using pickle::Value;

pickle::ValuePtr FindStateDict(const TorchFile& file, const std::string& source) {
  pickle::ValuePtr dict = file.root;
  if (dict && dict->kind == Value::Kind::kDict) {
    for (const char* key : {"model_state", "state_dict", "model"}) {
      if (pickle::ValuePtr inner = dict->Get(key); inner && inner->kind == Value::Kind::kDict) {
        dict = inner;
        break;
      }
    }
  }
  if (!dict || dict->kind != Value::Kind::kDict) {
    throw Error(source + ": no state_dict (expected a dict, or 'model_state' in one)");
  }
  return dict;
}

std::string StateDictMismatch::Describe() const {
  std::string out;
  const auto list = [&](const char* what, const std::vector<std::string>& names) {
    if (names.empty()) return;
    out += std::string("\n  ") + what + " (" + std::to_string(names.size()) + "):";
    for (size_t i = 0; i < names.size() && i < 20; ++i) out += " " + names[i];
    if (names.size() > 20) out += " ...";
  };
  list("missing", missing);
  list("unexpected", unexpected);
  list("wrong shape", mis_shaped);
  return out;
}

void LoadStateDict(torch::nn::Module& module, const TorchFile& file, const std::string& source) {
  std::map<std::string, torch::Tensor> targets;
  for (const auto& item : module.named_parameters(true)) targets[item.key()] = item.value();
  for (const auto& item : module.named_buffers(true)) targets[item.key()] = item.value();

  TorchTensors tensors(file);
  StateDictMismatch mismatch;
  std::map<std::string, torch::Tensor> found;
  for (const auto& [key, value] : FindStateDict(file, source)->dict) {
    if (key->kind != Value::Kind::kString || value->kind != Value::Kind::kTensor) continue;
    std::string name = key->s;
    if (name.rfind("module.", 0) == 0) name = name.substr(7);
    auto it = targets.find(name);
    if (it == targets.end()) {
      mismatch.unexpected.push_back(name);
      continue;
    }
    const torch::Tensor t = tensors.Get(value->tensor);
    if (t.sizes() != it->second.sizes()) {
      std::string shape = name + " " + std::to_string(t.dim()) + "d [";
      for (int64_t s : t.sizes()) shape += std::to_string(s) + ",";
      mismatch.mis_shaped.push_back(shape + "]");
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

}  // namespace monolss::nn
