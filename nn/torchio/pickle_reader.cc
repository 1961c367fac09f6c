#include "monolss/nn/torchio/pickle_reader.h"

#include <algorithm>
#include <cstring>

#include "monolss/core/error.h"

namespace monolss::torchio::pickle {
namespace {

ValuePtr Make(Value::Kind kind) {
  auto v = std::make_shared<Value>();
  v->kind = kind;
  return v;
}

class Machine {
 public:
  Machine(std::string_view data, const std::string& source, const PersistentLoad& load)
      : data_(data), source_(source), persistent_load_(load) {}

  Unpickled Run() {
    while (true) {
      const uint8_t op = Byte();
      switch (op) {
        case 0x80: Byte(); break;                     // PROTO
        case 0x95: Skip(8); break;                    // FRAME
        case '.': {                                   // STOP
          Unpickled out{Pop(), pos_};
          return out;
        }
        case '(': marks_.push_back(stack_.size()); break;  // MARK
        case 'N': stack_.push_back(Make(Value::Kind::kNone)); break;
        case 0x88: PushBool(true); break;   // NEWTRUE
        case 0x89: PushBool(false); break;  // NEWFALSE
        case 'J': PushInt(static_cast<int32_t>(Uint(4))); break;  // BININT
        case 'K': PushInt(Uint(1)); break;                        // BININT1
        case 'M': PushInt(Uint(2)); break;                        // BININT2
        case 0x8a: PushLong(Uint(1)); break;  // LONG1
        case 0x8b: PushLong(Uint(4)); break;  // LONG4
        case 'G': {                                               // BINFLOAT (big-endian)
          uint64_t bits = 0;
          for (int k = 0; k < 8; ++k) bits = (bits << 8) | Byte();
          auto v = Make(Value::Kind::kFloat);
          std::memcpy(&v->f, &bits, 8);
          stack_.push_back(v);
          break;
        }
        case 'X': PushString(Value::Kind::kString, Uint(4)); break;    // BINUNICODE
        case 0x8c: PushString(Value::Kind::kString, Uint(1)); break;   // SHORT_BINUNICODE
        case 0x8d: PushString(Value::Kind::kString, Uint(8)); break;   // BINUNICODE8
        case 'T': PushString(Value::Kind::kString, Uint(4)); break;    // BINSTRING
        case 'U': PushString(Value::Kind::kString, Uint(1)); break;    // SHORT_BINSTRING
        case 'B': PushString(Value::Kind::kBytes, Uint(4)); break;     // BINBYTES
        case 'C': PushString(Value::Kind::kBytes, Uint(1)); break;     // SHORT_BINBYTES
        case 0x8e: PushString(Value::Kind::kBytes, Uint(8)); break;    // BINBYTES8
        case '}': stack_.push_back(Make(Value::Kind::kDict)); break;   // EMPTY_DICT
        case ']': stack_.push_back(Make(Value::Kind::kList)); break;   // EMPTY_LIST
        case ')': stack_.push_back(Make(Value::Kind::kTuple)); break;  // EMPTY_TUPLE
        case 't': {                                                    // TUPLE
          auto v = Make(Value::Kind::kTuple);
          v->items = PopToMark();
          stack_.push_back(v);
          break;
        }
        case 0x85: case 0x86: case 0x87: {  // TUPLE1..3
          const size_t n = op - 0x84;
          auto v = Make(Value::Kind::kTuple);
          Need(n);
          v->items.assign(stack_.end() - n, stack_.end());
          stack_.resize(stack_.size() - n);
          stack_.push_back(v);
          break;
        }
        case 'l': {  // LIST
          auto v = Make(Value::Kind::kList);
          v->items = PopToMark();
          stack_.push_back(v);
          break;
        }
        case 'a': {  // APPEND
          ValuePtr item = Pop();
          ValuePtr list = Top(Value::Kind::kList);
          RejectCycle(item, list);
          list->items.push_back(item);
          break;
        }
        case 'e': {  // APPENDS
          std::vector<ValuePtr> items = PopToMark();
          ValuePtr list = Top(Value::Kind::kList);
          for (const ValuePtr& item : items) RejectCycle(item, list);
          list->items.insert(list->items.end(), items.begin(), items.end());
          break;
        }
        case 'd': {  // DICT
          std::vector<ValuePtr> items = PopToMark();
          auto v = Make(Value::Kind::kDict);
          AddPairs(v, items);
          stack_.push_back(v);
          break;
        }
        case 's': {  // SETITEM
          ValuePtr value = Pop(), key = Pop();
          AddPairs(Top(Value::Kind::kDict), {key, value});
          break;
        }
        case 'u': {  // SETITEMS
          std::vector<ValuePtr> items = PopToMark();
          AddPairs(Top(Value::Kind::kDict), items);
          break;
        }
        case 'q': Memo(Uint(1)); break;                // BINPUT
        case 'r': Memo(Uint(4)); break;                // LONG_BINPUT
        case 0x94: Memo(memo_.size()); break;          // MEMOIZE
        case 'h': PushMemo(Uint(1)); break;            // BINGET
        case 'j': PushMemo(Uint(4)); break;            // LONG_BINGET
        case '0': Pop(); break;                        // POP
        case '1': PopToMark(); break;                  // POP_MARK
        case '2': Need(1); stack_.push_back(stack_.back()); break;  // DUP
        case 'c': {                                    // GLOBAL "module\nname\n"
          const std::string module = Line(), name = Line();
          PushGlobal(module + "." + name);
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          ValuePtr name = Pop(), module = Pop();
          if (name->kind != Value::Kind::kString || module->kind != Value::Kind::kString) {
            Fail("STACK_GLOBAL needs two strings");
          }
          PushGlobal(module->s + "." + name->s);
          break;
        }
        case 'R': case 0x81: {  // REDUCE, NEWOBJ
          ValuePtr args = Pop(), callable = Pop();
          stack_.push_back(Call(callable, args));
          break;
        }
        case 'b': {  // BUILD
          ValuePtr state = Pop();
          Build(Top(), state);
          break;
        }
        case 'Q': {  // BINPERSID
          ValuePtr pid = Pop();
          if (!persistent_load_) Fail("persistent id without a storage table");
          stack_.push_back(persistent_load_(pid));
          break;
        }
        default: {
          char text[64];
          std::snprintf(text, sizeof(text), "unsupported pickle opcode 0x%02x at byte %zu", op,
                        pos_ - 1);
          Fail(text);
        }
      }
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(source_ + ": corrupt or unsupported pickle: " + what);
  }
  uint8_t Byte() {
    if (pos_ >= data_.size()) Fail("truncated");
    return static_cast<uint8_t>(data_[pos_++]);
  }
  void Skip(size_t n) {
    if (data_.size() - pos_ < n) Fail("truncated");
    pos_ += n;
  }
  uint64_t Uint(int bytes) {  // little-endian
    uint64_t v = 0;
    for (int k = 0; k < bytes; ++k) v |= static_cast<uint64_t>(Byte()) << (8 * k);
    return v;
  }
  // Little-endian two's complement of n bytes. Wider than 64 bits (the legacy format's magic
  // number) is kept as its raw bytes in `s`.
  void PushLong(uint64_t n) {
    if (n > 8) {
      if (n > 64) Fail("integer too wide");
      PushString(Value::Kind::kInt, n);
      return;
    }
    uint64_t v = 0;
    for (uint64_t k = 0; k < n; ++k) v |= static_cast<uint64_t>(Byte()) << (8 * k);
    if (n > 0 && n < 8 && (v >> (8 * n - 1)) & 1) v |= ~uint64_t{0} << (8 * n);
    PushInt(static_cast<int64_t>(v));
  }
  std::string Line() {
    const size_t end = data_.find('\n', pos_);
    if (end == std::string_view::npos) Fail("truncated");
    std::string line(data_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return line;
  }
  void Need(size_t n) const {
    const size_t floor = marks_.empty() ? 0 : marks_.back();
    if (stack_.size() < floor + n) Fail("stack underflow");
  }
  ValuePtr Pop() {
    Need(1);
    ValuePtr v = stack_.back();
    stack_.pop_back();
    return v;
  }
  ValuePtr Top(Value::Kind kind) {
    ValuePtr v = Top();
    if (v->kind != kind) Fail("expected a " + Make(kind)->KindName() + ", found a " + v->KindName());
    return v;
  }
  ValuePtr Top() {
    Need(1);
    return stack_.back();
  }
  std::vector<ValuePtr> PopToMark() {
    if (marks_.empty()) Fail("no mark");
    const size_t mark = marks_.back();
    marks_.pop_back();
    std::vector<ValuePtr> items(stack_.begin() + mark, stack_.end());
    stack_.resize(mark);
    return items;
  }
  void PushBool(bool b) {
    auto v = Make(Value::Kind::kBool);
    v->b = b;
    stack_.push_back(v);
  }
  void PushInt(int64_t i) {
    auto v = Make(Value::Kind::kInt);
    v->i = i;
    stack_.push_back(v);
  }
  void PushString(Value::Kind kind, uint64_t length) {
    if (length > data_.size() - pos_) Fail("truncated string");
    auto v = Make(kind);
    v->s = std::string(data_.substr(pos_, length));
    pos_ += length;
    stack_.push_back(v);
  }
  void PushGlobal(const std::string& name) {
    auto v = Make(Value::Kind::kGlobal);
    v->s = name;
    stack_.push_back(v);
  }
  void Memo(uint64_t index) {
    if (index > (1u << 24)) Fail("memo index too large");
    if (memo_.size() <= index) memo_.resize(index + 1);
    memo_[index] = Top();
  }
  void PushMemo(uint64_t index) {
    if (index >= memo_.size() || !memo_[index]) Fail("memo entry missing");
    stack_.push_back(memo_[index]);
  }
  // Values are shared pointers: a container that (through memo references) ended up inside
  // itself would never be freed. Checkpoints hold no cycles, so they are rejected.
  static bool Reaches(const Value* from, const Value* target, std::vector<const Value*>* seen) {
    if (from == target) return true;
    if (std::find(seen->begin(), seen->end(), from) != seen->end()) return false;
    seen->push_back(from);
    for (const ValuePtr& item : from->items)
      if (Reaches(item.get(), target, seen)) return true;
    for (const auto& [k, v] : from->dict)
      if (Reaches(k.get(), target, seen) || Reaches(v.get(), target, seen)) return true;
    for (const auto& [k, v] : from->attributes)
      if (Reaches(v.get(), target, seen)) return true;
    for (const ValuePtr& v : {from->callable, from->args})
      if (v && Reaches(v.get(), target, seen)) return true;
    return false;
  }
  void RejectCycle(const ValuePtr& inserted, const ValuePtr& container) {
    const bool leaf = inserted->items.empty() && inserted->dict.empty() &&
                      inserted->attributes.empty() && !inserted->callable && !inserted->args;
    if (leaf && inserted != container) return;
    std::vector<const Value*> seen;
    if (Reaches(inserted.get(), container.get(), &seen)) Fail("cyclic structure");
  }

  void AddPairs(const ValuePtr& dict, const std::vector<ValuePtr>& items) {
    if (items.size() % 2) Fail("odd number of dict items");
    for (const ValuePtr& item : items) RejectCycle(item, dict);
    for (size_t k = 0; k < items.size(); k += 2) dict->dict.emplace_back(items[k], items[k + 1]);
  }

  static int64_t IntOf(const ValuePtr& v, bool* ok) {
    if (v->kind != Value::Kind::kInt) *ok = false;
    return v->i;
  }

  std::vector<int64_t> IntTuple(const ValuePtr& v) {
    if (v->kind != Value::Kind::kTuple && v->kind != Value::Kind::kList) Fail("expected a tuple");
    std::vector<int64_t> out;
    bool ok = true;
    for (const ValuePtr& item : v->items) out.push_back(IntOf(item, &ok));
    if (!ok) Fail("expected a tuple of ints");
    return out;
  }

  ValuePtr Call(const ValuePtr& callable, const ValuePtr& args) {
    if (args->kind != Value::Kind::kTuple) Fail("REDUCE arguments are not a tuple");
    const std::string name = callable->kind == Value::Kind::kGlobal ? callable->s : "";
    const std::vector<ValuePtr>& a = args->items;
    if (name == "collections.OrderedDict") {
      auto v = Make(Value::Kind::kDict);
      if (!a.empty() && a[0]->kind == Value::Kind::kList) {  // OrderedDict([(k, v), ...])
        for (const ValuePtr& pair : a[0]->items) {
          if (pair->items.size() != 2) Fail("OrderedDict item is not a pair");
          v->dict.emplace_back(pair->items[0], pair->items[1]);
        }
      }
      return v;
    }
    if (name == "torch._utils._rebuild_tensor_v2" || name == "torch._utils._rebuild_tensor") {
      if (a.size() < 4 || a[0]->kind != Value::Kind::kStorage || a[1]->kind != Value::Kind::kInt) {
        Fail("malformed " + name);
      }
      auto v = Make(Value::Kind::kTensor);
      v->tensor.storage_key = a[0]->s;
      v->tensor.dtype = a[0]->storage_dtype;
      v->tensor.storage_offset = a[1]->i;
      v->tensor.sizes = IntTuple(a[2]);
      v->tensor.strides = IntTuple(a[3]);
      if (v->tensor.sizes.size() != v->tensor.strides.size()) Fail("sizes and strides differ");
      if (v->tensor.sizes.size() > 16) Fail("too many tensor dimensions");
      v->tensor.requires_grad = a.size() > 4 && a[4]->kind == Value::Kind::kBool && a[4]->b;
      CheckBounds(v->tensor, a[0]->i);
      return v;
    }
    if (name == "torch._utils._rebuild_parameter") {
      if (a.empty() || a[0]->kind != Value::Kind::kTensor) Fail("malformed _rebuild_parameter");
      return a[0];
    }
    // Anything else (e.g. torch.Size) is kept uninterpreted.
    auto v = Make(Value::Kind::kObject);
    v->callable = callable;
    v->args = args;
    return v;
  }

  // A tensor must stay inside its storage, whatever the file says.
  void CheckBounds(const TensorRef& t, int64_t storage_numel) {
    if (t.storage_offset < 0 || t.storage_offset > (int64_t{1} << 40)) Fail("invalid storage offset");
    __int128 last = t.storage_offset;  // sizes and strides are each below 2^40: no overflow
    for (size_t d = 0; d < t.sizes.size(); ++d) {
      if (t.sizes[d] < 0 || t.strides[d] < 0 || t.sizes[d] > (int64_t{1} << 40) ||
          t.strides[d] > (int64_t{1} << 40)) {
        Fail("invalid tensor size or stride");
      }
      if (t.sizes[d] == 0) return;  // empty tensor
      last += static_cast<__int128>(t.sizes[d] - 1) * t.strides[d];
    }
    if (last >= storage_numel) Fail("tensor extends past its storage");
  }

  void Build(const ValuePtr& target, const ValuePtr& state) {
    if (target->kind == Value::Kind::kDict && state->kind == Value::Kind::kDict) {
      RejectCycle(state, target);
      for (const auto& [key, value] : state->dict) {
        if (key->kind == Value::Kind::kString) target->attributes[key->s] = value;
      }
    }
    // Other BUILD states (object __setstate__) carry nothing a checkpoint reader needs.
  }

  std::string_view data_;
  const std::string& source_;
  const PersistentLoad& persistent_load_;
  size_t pos_ = 0;
  std::vector<ValuePtr> stack_;
  std::vector<size_t> marks_;
  std::vector<ValuePtr> memo_;
};

}  // namespace

bool StorageDTypeFromName(const std::string& global, DType* dtype) {
  static const std::pair<const char*, DType> kTypes[] = {
      {"torch.FloatStorage", DType::kFloat32}, {"torch.DoubleStorage", DType::kFloat64},
      {"torch.HalfStorage", DType::kFloat16},  {"torch.BFloat16Storage", DType::kBFloat16},
      {"torch.LongStorage", DType::kInt64},    {"torch.IntStorage", DType::kInt32},
      {"torch.ShortStorage", DType::kInt16},   {"torch.CharStorage", DType::kInt8},
      {"torch.ByteStorage", DType::kUInt8},    {"torch.BoolStorage", DType::kBool}};
  for (const auto& [name, type] : kTypes) {
    if (global == name) {
      *dtype = type;
      return true;
    }
  }
  return false;
}

int ElementSize(DType dtype) {
  switch (dtype) {
    case DType::kFloat64: case DType::kInt64: return 8;
    case DType::kFloat32: case DType::kInt32: return 4;
    case DType::kFloat16: case DType::kBFloat16: case DType::kInt16: return 2;
    default: return 1;
  }
}

const char* DTypeName(DType dtype) {
  static const char* kNames[] = {"float32", "float64", "float16", "bfloat16", "int64",
                                 "int32",   "int16",   "int8",    "uint8",    "bool"};
  return kNames[static_cast<int>(dtype)];
}

int64_t TensorRef::NumElements() const {
  int64_t n = 1;
  for (int64_t s : sizes) n *= s;
  return n;
}

ValuePtr Value::Get(const std::string& key) const {
  if (kind != Kind::kDict) return nullptr;
  for (const auto& [k, v] : dict) {
    if (k->kind == Kind::kString && k->s == key) return v;
  }
  return nullptr;
}

std::string Value::KindName() const {
  static const char* kNames[] = {"None", "bool",    "int",    "float",  "str",   "bytes", "tuple",
                                 "list", "dict",    "storage", "tensor", "global", "object"};
  return kNames[static_cast<int>(kind)];
}

Unpickled Unpickle(std::string_view data, const std::string& source,
                   const PersistentLoad& persistent_load) {
  return Machine(data, source, persistent_load).Run();
}

}  // namespace monolss::torchio::pickle
