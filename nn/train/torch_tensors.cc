#include "monolss/nn/train/internal/torch_tensors.h"

namespace monolss::train {
namespace {

torch::Dtype ToTorch(torchio::pickle::DType dtype) {
  switch (dtype) {
    case torchio::pickle::DType::kFloat32: return torch::kFloat32;
    case torchio::pickle::DType::kFloat64: return torch::kFloat64;
    case torchio::pickle::DType::kFloat16: return torch::kFloat16;
    case torchio::pickle::DType::kBFloat16: return torch::kBFloat16;
    case torchio::pickle::DType::kInt64: return torch::kInt64;
    case torchio::pickle::DType::kInt32: return torch::kInt32;
    case torchio::pickle::DType::kInt16: return torch::kInt16;
    case torchio::pickle::DType::kInt8: return torch::kInt8;
    case torchio::pickle::DType::kUInt8: return torch::kUInt8;
    case torchio::pickle::DType::kBool: return torch::kBool;
  }
  return torch::kFloat32;
}

}  // namespace

torch::Tensor TorchTensors::Get(const torchio::pickle::TensorRef& ref) {
  auto it = storages_.find(ref.storage_key);
  if (it == storages_.end()) {
    const torchio::TorchStorage& st = file_.storages.at(ref.storage_key);
    torch::Tensor flat = torch::empty({st.numel}, torch::TensorOptions().dtype(ToTorch(st.dtype)));
    std::memcpy(flat.data_ptr(), st.bytes.data(), st.numel * torchio::pickle::ElementSize(st.dtype));
    it = storages_.emplace(ref.storage_key, flat).first;
  }
  return it->second.as_strided(ref.sizes, ref.strides, ref.storage_offset);
}

}  // namespace monolss::train
