// Reading files written by torch.save, in both of its formats, without Python or LibTorch:
//   - zip (torch >= 1.6): ARCHIVE/data.pkl plus one ARCHIVE/data/<key> entry per storage;
//   - legacy (torch < 1.6, e.g. the official MonoLSS code's torch 1.3.1): a magic number,
//     protocol and system-info pickles, the object pickle, a pickle of the storage keys, then
//     each storage as an int64 element count and its raw little-endian bytes.
// Tensors come back as TensorRefs into the storages (views and shared storages preserved).
#pragma once

#include <map>
#include <string>

#include "monolss/nn/torchio/pickle_value.h"

namespace monolss::torchio {

struct TorchStorage {
  pickle::DType dtype = pickle::DType::kFloat32;
  int64_t numel = 0;
  std::string bytes;  // numel * element size, little-endian
};

struct TorchFile {
  enum class Format { kZip, kLegacy };
  Format format = Format::kZip;
  pickle::ValuePtr root;
  std::map<std::string, TorchStorage> storages;
};

// Throws monolss::Error naming the file for a missing, truncated or corrupt file.
TorchFile ReadTorchFile(const std::string& path);
TorchFile ParseTorchFile(const std::string& bytes, const std::string& source);

// Element `index` (row-major over sizes) of a tensor, converted to double.
double TensorElement(const TorchFile& file, const pickle::TensorRef& tensor, int64_t index);

}  // namespace monolss::torchio
