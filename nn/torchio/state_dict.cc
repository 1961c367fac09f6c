#include "monolss/nn/torchio/state_dict.h"

#include <cstring>

#include "monolss/core/error.h"

namespace monolss::torchio {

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

std::vector<std::pair<std::string, pickle::TensorRef>> StateDictTensors(const TorchFile& file,
                                                                        const std::string& source) {
  std::vector<std::pair<std::string, pickle::TensorRef>> out;
  for (const auto& [key, value] : FindStateDict(file, source)->dict) {
    if (key->kind != Value::Kind::kString || value->kind != Value::Kind::kTensor) continue;
    std::string name = key->s;
    if (name.rfind("module.", 0) == 0) name = name.substr(7);
    out.emplace_back(name, value->tensor);
  }
  return out;
}

std::vector<float> TensorAsFloats(const TorchFile& file, const pickle::TensorRef& tensor) {
  const int64_t n = tensor.NumElements();
  std::vector<float> out(n);
  const TorchStorage& st = file.storages.at(tensor.storage_key);
  bool contiguous = st.dtype == pickle::DType::kFloat32;
  int64_t expected_stride = 1;
  for (int d = static_cast<int>(tensor.sizes.size()) - 1; d >= 0 && contiguous; --d) {
    if (tensor.sizes[d] != 1 && tensor.strides[d] != expected_stride) contiguous = false;
    expected_stride *= tensor.sizes[d];
  }
  if (contiguous) {
    std::memcpy(out.data(), st.bytes.data() + tensor.storage_offset * sizeof(float), n * sizeof(float));
  } else {
    for (int64_t i = 0; i < n; ++i) out[i] = static_cast<float>(TensorElement(file, tensor, i));
  }
  return out;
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

std::string DescribeShape(const std::string& name, const std::vector<int64_t>& sizes) {
  std::string shape = name + " " + std::to_string(sizes.size()) + "d [";
  for (int64_t s : sizes) shape += std::to_string(s) + ",";
  return shape + "]";
}

}  // namespace monolss::torchio
