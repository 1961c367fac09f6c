#include "nn/train/torch_tensors.h"

namespace monolss {
namespace {

torch::Dtype ToTorch(pickle::DType dtype) {
  switch (dtype) {
    case pickle::DType::kFloat32: return torch::kFloat32;
    case pickle::DType::kFloat64: return torch::kFloat64;
    case pickle::DType::kFloat16: return torch::kFloat16;
    case pickle::DType::kBFloat16: return torch::kBFloat16;
    case pickle::DType::kInt64: return torch::kInt64;
    case pickle::DType::kInt32: return torch::kInt32;
    case pickle::DType::kInt16: return torch::kInt16;
    case pickle::DType::kInt8: return torch::kInt8;
    case pickle::DType::kUInt8: return torch::kUInt8;
    case pickle::DType::kBool: return torch::kBool;
  }
  return torch::kFloat32;
}

}  // namespace

torch::Tensor TorchTensors::Get(const pickle::TensorRef& ref) {
  auto it = storages_.find(ref.storage_key);
  if (it == storages_.end()) {
    const TorchStorage& st = file_.storages.at(ref.storage_key);
    torch::Tensor flat = torch::empty({st.numel}, torch::TensorOptions().dtype(ToTorch(st.dtype)));
    std::memcpy(flat.data_ptr(), st.bytes.data(), st.numel * pickle::ElementSize(st.dtype));
    it = storages_.emplace(ref.storage_key, flat).first;
  }
  return it->second.as_strided(ref.sizes, ref.strides, ref.storage_offset);
}

}  // namespace monolss
