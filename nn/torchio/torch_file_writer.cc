#include "monolss/nn/torchio/torch_file_writer.h"


#include <cstring>

#include "monolss/core/error.h"
#include "monolss/core/zip_writer.h"

namespace monolss::torchio {
namespace {

using pickle::Value;

const char* StorageClass(pickle::DType dtype) {
  switch (dtype) {
    case pickle::DType::kFloat32: return "FloatStorage";
    case pickle::DType::kFloat64: return "DoubleStorage";
    case pickle::DType::kFloat16: return "HalfStorage";
    case pickle::DType::kBFloat16: return "BFloat16Storage";
    case pickle::DType::kInt64: return "LongStorage";
    case pickle::DType::kInt32: return "IntStorage";
    case pickle::DType::kInt16: return "ShortStorage";
    case pickle::DType::kInt8: return "CharStorage";
    case pickle::DType::kUInt8: return "ByteStorage";
    case pickle::DType::kBool: return "BoolStorage";
  }
  return "FloatStorage";
}

class Pickler {
 public:
  // Storage sizes go into the persistent ids of the tensors.
  explicit Pickler(const std::map<std::string, TorchStorage>& storages) : storages_(storages) {}

  std::string Run(const pickle::ValuePtr& v) {
    out_ = "\x80\x02";
    Save(*v);
    out_ += '.';
    return out_;
  }

 private:
  void Byte(uint8_t b) { out_ += static_cast<char>(b); }
  void Uint(uint64_t v, int bytes) {
    for (int k = 0; k < bytes; ++k) Byte(static_cast<uint8_t>(v >> (8 * k)));
  }
  void Int(int64_t i) {
    if (i >= 0 && i < 256) {
      Byte('K');
      Uint(i, 1);
    } else if (i >= 0 && i < 65536) {
      Byte('M');
      Uint(i, 2);
    } else if (i >= INT32_MIN && i <= INT32_MAX) {
      Byte('J');
      Uint(static_cast<uint32_t>(static_cast<int32_t>(i)), 4);
    } else {
      Byte(0x8a);
      Byte(8);
      Uint(static_cast<uint64_t>(i), 8);
    }
  }
  void String(const std::string& s) {
    Byte('X');
    Uint(s.size(), 4);
    out_ += s;
  }
  void Global(const std::string& module, const std::string& name) {
    out_ += 'c' + module + '\n' + name + '\n';
  }
  void Save(const Value& v) {
    switch (v.kind) {
      case Value::Kind::kNone: Byte('N'); break;
      case Value::Kind::kBool: Byte(v.b ? 0x88 : 0x89); break;
      case Value::Kind::kInt:
        if (!v.s.empty()) throw Error("cannot write an integer wider than 64 bits");
        Int(v.i);
        break;
      case Value::Kind::kFloat: {
        uint64_t bits;
        std::memcpy(&bits, &v.f, 8);
        Byte('G');
        for (int k = 7; k >= 0; --k) Byte(static_cast<uint8_t>(bits >> (8 * k)));
        break;
      }
      case Value::Kind::kString: String(v.s); break;
      case Value::Kind::kBytes:
        Byte('B');
        Uint(v.s.size(), 4);
        out_ += v.s;
        break;
      case Value::Kind::kTuple:
      case Value::Kind::kList:
        Byte(v.kind == Value::Kind::kTuple ? '(' : ']');
        if (v.kind == Value::Kind::kList) Byte('(');
        for (const pickle::ValuePtr& item : v.items) Save(*item);
        Byte(v.kind == Value::Kind::kTuple ? 't' : 'e');
        break;
      case Value::Kind::kDict:
        if (!v.attributes.empty()) {
          Global("collections", "OrderedDict");
          Byte(')');
          Byte('R');
        } else {
          Byte('}');
        }
        if (!v.dict.empty()) {
          Byte('(');
          for (const auto& [key, value] : v.dict) {
            Save(*key);
            Save(*value);
          }
          Byte('u');
        }
        if (!v.attributes.empty()) {
          Byte('}');
          Byte('(');
          for (const auto& [name, value] : v.attributes) {
            String(name);
            Save(*value);
          }
          Byte('u');
          Byte('b');
        }
        break;
      case Value::Kind::kTensor: SaveTensor(v.tensor); break;
      case Value::Kind::kGlobal: {
        const size_t dot = v.s.rfind('.');
        Global(v.s.substr(0, dot), v.s.substr(dot + 1));
        break;
      }
      case Value::Kind::kObject:
        Save(*v.callable);
        Save(*v.args);
        Byte('R');
        break;
      case Value::Kind::kStorage:
        throw Error("a bare storage cannot be written");
    }
  }
  void SaveTensor(const pickle::TensorRef& t) {
    Global("torch._utils", "_rebuild_tensor_v2");
    Byte('(');
    // The storage, as a persistent id: ('storage', torch.XStorage, key, 'cpu', numel).
    Byte('(');
    String("storage");
    Global("torch", StorageClass(t.dtype));
    String(t.storage_key);
    String("cpu");
    const auto it = storages_.find(t.storage_key);
    Int(it != storages_.end() ? it->second.numel : 0);
    Byte('t');
    Byte('Q');
    Int(t.storage_offset);
    Byte('(');
    for (int64_t s : t.sizes) Int(s);
    Byte('t');
    Byte('(');
    for (int64_t s : t.strides) Int(s);
    Byte('t');
    Byte(t.requires_grad ? 0x88 : 0x89);
    Global("collections", "OrderedDict");  // backward hooks: an empty OrderedDict
    Byte(')');
    Byte('R');
    Byte('t');
    Byte('R');
  }

  const std::map<std::string, TorchStorage>& storages_;
  std::string out_;
};

}  // namespace

void WriteTorchFile(const std::string& path, const pickle::ValuePtr& root,
                    const std::map<std::string, TorchStorage>& storages) {
  const std::string data_pkl = Pickler(storages).Run(root);
  const std::string version = "3\n";
  std::vector<ZipEntry> entries = {{"archive/data.pkl", data_pkl}};
  for (const auto& [key, st] : storages) entries.push_back({"archive/data/" + key, st.bytes});
  entries.push_back({"archive/version", version});
  WriteZipAtomically(path, entries);
}

}  // namespace monolss::torchio
