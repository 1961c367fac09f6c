// The values a PyTorch checkpoint's pickle can hold, as a small tree: None, bools, ints, floats,
// strings, bytes, tuples, lists, (ordered) dicts, and references to tensors in the file's
// storages. Torch-free, so the reader can be tested and fuzzed without LibTorch.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace monolss::torchio::pickle {

// Element types of torch storages (torch.FloatStorage, ...).
enum class DType { kFloat32, kFloat64, kFloat16, kBFloat16, kInt64, kInt32, kInt16, kInt8, kUInt8, kBool };
int ElementSize(DType dtype);
// torch.save's storage classes: "torch.FloatStorage" -> kFloat32, ...; false if unknown.
bool StorageDTypeFromName(const std::string& global, DType* dtype);
const char* DTypeName(DType dtype);

// A view into a storage: torch._utils._rebuild_tensor_v2(storage, offset, size, stride, ...).
struct TensorRef {
  std::string storage_key;
  DType dtype = DType::kFloat32;
  int64_t storage_offset = 0;  // in elements
  std::vector<int64_t> sizes, strides;
  bool requires_grad = false;
  int64_t NumElements() const;
};

struct Value;
using ValuePtr = std::shared_ptr<Value>;

struct Value {
  enum class Kind {
    kNone, kBool, kInt, kFloat, kString, kBytes, kTuple, kList, kDict,
    kStorage,  // a torch storage: s = key, storage_dtype, i = number of elements
    kTensor, kGlobal, kObject
  };
  Kind kind = Kind::kNone;
  bool b = false;
  int64_t i = 0;  // for ints wider than 64 bits: 0, with the raw bytes in s
  double f = 0;
  std::string s;                               // string, bytes, or "module.name" of a global
  std::vector<ValuePtr> items;                 // tuple, list
  std::vector<std::pair<ValuePtr, ValuePtr>> dict;  // insertion order kept
  std::map<std::string, ValuePtr> attributes;  // BUILD state of a dict (e.g. OrderedDict._metadata)
  DType storage_dtype = DType::kFloat32;
  TensorRef tensor;
  ValuePtr callable, args;                     // an object we do not interpret: callable(*args)
  // Set by the reader: the nesting depth (1 for a leaf), and whether the value has been put into
  // a container (from then on it may not change: no cycles, and depths stay true).
  uint32_t depth = 1;
  bool sealed = false;

  // Dict lookup by string key; nullptr when absent or not a dict.
  ValuePtr Get(const std::string& key) const;
  std::string KindName() const;
};

}  // namespace monolss::torchio::pickle
