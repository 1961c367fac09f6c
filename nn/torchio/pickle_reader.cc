#include "monolss/nn/torchio/pickle_reader.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <unordered_map>

#include "monolss/core/error.h"

namespace monolss::torchio::pickle {
namespace {

// What a pickle may build: far above any checkpoint (the official one: ~3,000 values, depth 6,
// 40 KB of pickle) and low enough that no file exhausts memory or time (every opcode is O(1)
// but the ones that move a mark's items, and each item moves once).
constexpr size_t kMaxPickleBytes = size_t{64} << 20;
constexpr uint32_t kMaxDepth = 100;
constexpr size_t kMaxValues = size_t{1} << 20;  // objects made: ~300 MB at most
constexpr size_t kMaxPushes = size_t{1} << 22;  // references put on the stack: 64 MB at most
constexpr size_t kMaxMemo = size_t{1} << 20;

// The globals a checkpoint may name, as torch.load(weights_only=True) allows them: the tensor
// rebuild functions, the storage types (in persistent ids) and OrderedDict. Nothing is called;
// anything else (posix.system, builtins.eval, a model class) is refused.
bool AllowedGlobal(const std::string& name) {
  static const char* const kAllowed[] = {
      "collections.OrderedDict", "torch._utils._rebuild_tensor_v2", "torch._utils._rebuild_tensor",
      "torch._utils._rebuild_parameter"};
  for (const char* allowed : kAllowed) {
    if (name == allowed) return true;
  }
  DType dtype;
  return StorageDTypeFromName(name, &dtype);
}

class Machine {
 public:
  Machine(std::string_view data, const std::string& source, const PersistentLoad& load)
      : data_(data.substr(0, std::min(data.size(), kMaxPickleBytes))),
        longer_than_allowed_(data.size() > kMaxPickleBytes),
        source_(source),
        persistent_load_(load) {}

  Unpickled Run() {
    while (true) {
      const size_t at = pos_;
      const uint8_t op = Byte();
      switch (op) {
        case 0x80: Byte(); break;                     // PROTO
        case 0x95: Skip(8); break;                    // FRAME
        case '.': {                                   // STOP
          Unpickled out{Pop(), pos_};
          return out;
        }
        case '(':  // MARK
          if (marks_.size() >= kMaxDepth)
            Fail("nested deeper than " + std::to_string(kMaxDepth) + " levels");
          marks_.push_back(stack_.size());
          break;
        case 'N':
          Push(none_);
          break;
        case 0x88:
          Push(true_);
          break;  // NEWTRUE
        case 0x89:
          Push(false_);
          break;                                                  // NEWFALSE
        case 'J': PushInt(static_cast<int32_t>(Uint(4))); break;  // BININT
        case 'K': PushInt(Uint(1)); break;                        // BININT1
        case 'M': PushInt(Uint(2)); break;                        // BININT2
        case 0x8a: PushLong(Uint(1)); break;  // LONG1
        case 0x8b: PushLong(Uint(4)); break;  // LONG4
        case 'G': {                                               // BINFLOAT (big-endian)
          uint64_t bits = 0;
          for (int k = 0; k < 8; ++k) bits = (bits << 8) | Byte();
          ValuePtr v = New(Value::Kind::kFloat);
          std::memcpy(&v->f, &bits, 8);
          Push(v);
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
        case '}':
          Push(New(Value::Kind::kDict));
          break;  // EMPTY_DICT
        case ']':
          Push(New(Value::Kind::kList));
          break;  // EMPTY_LIST
        case ')':
          Push(New(Value::Kind::kTuple));
          break;     // EMPTY_TUPLE
        case 't':    // TUPLE
        case 'l': {  // LIST
          ValuePtr v = New(op == 't' ? Value::Kind::kTuple : Value::Kind::kList);
          for (const ValuePtr& item : PopToMark()) Append(v, item);
          Push(v);
          break;
        }
        case 0x85: case 0x86: case 0x87: {  // TUPLE1..3
          const size_t n = op - 0x84;
          Need(n);
          ValuePtr v = New(Value::Kind::kTuple);
          for (size_t k = stack_.size() - n; k < stack_.size(); ++k) Append(v, stack_[k]);
          stack_.resize(stack_.size() - n);
          Push(v);
          break;
        }
        case 'a': {  // APPEND
          ValuePtr item = Pop();
          Append(Open(Top(Value::Kind::kList)), item);
          break;
        }
        case 'e': {  // APPENDS
          std::vector<ValuePtr> items = PopToMark();
          const ValuePtr list = Open(Top(Value::Kind::kList));
          for (const ValuePtr& item : items) Append(list, item);
          break;
        }
        case 'd': {  // DICT
          std::vector<ValuePtr> items = PopToMark();
          ValuePtr v = New(Value::Kind::kDict);
          AddPairs(v, items);
          Push(v);
          break;
        }
        case 's': {  // SETITEM
          ValuePtr value = Pop(), key = Pop();
          AddPairs(Open(Top(Value::Kind::kDict)), {key, value});
          break;
        }
        case 'u': {  // SETITEMS
          std::vector<ValuePtr> items = PopToMark();
          AddPairs(Open(Top(Value::Kind::kDict)), items);
          break;
        }
        case 'q': Memo(Uint(1)); break;                // BINPUT
        case 'r': Memo(Uint(4)); break;                // LONG_BINPUT
        case 0x94: Memo(memo_.size()); break;          // MEMOIZE
        case 'h': PushMemo(Uint(1)); break;            // BINGET
        case 'j': PushMemo(Uint(4)); break;            // LONG_BINGET
        case '0': Pop(); break;                        // POP
        case '1': PopToMark(); break;                  // POP_MARK
        case '2':
          Push(Top());
          break;                                       // DUP
        case 'c': {                                    // GLOBAL "module\nname\n"
          const std::string module = Line(), name = Line();
          PushGlobal(module + "." + name, at);
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          ValuePtr name = Pop(), module = Pop();
          if (name->kind != Value::Kind::kString || module->kind != Value::Kind::kString) {
            Fail("STACK_GLOBAL needs two strings");
          }
          PushGlobal(module->s + "." + name->s, at);
          break;
        }
        case 'R': case 0x81: {  // REDUCE, NEWOBJ
          ValuePtr args = Pop(), callable = Pop();
          Push(Call(callable, args));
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
          Push(persistent_load_(pid));
          break;
        }
        default: {
          char text[64];
          std::snprintf(text, sizeof(text), "unsupported pickle opcode 0x%02x at byte %zu", op, at);
          Fail(text);
        }
      }
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(source_ + ": corrupt or unsupported pickle: " + what);
  }
  [[noreturn]] void Truncated() const {
    if (longer_than_allowed_)
      Fail("longer than the " + std::to_string(kMaxPickleBytes >> 20) +
           " MB a checkpoint's pickle may take");
    Fail("truncated");
  }
  uint8_t Byte() {
    if (pos_ >= data_.size()) Truncated();
    return static_cast<uint8_t>(data_[pos_++]);
  }
  void Skip(size_t n) {
    if (data_.size() - pos_ < n) Truncated();
    pos_ += n;
  }
  uint64_t Uint(int bytes) {  // little-endian
    uint64_t v = 0;
    for (int k = 0; k < bytes; ++k) v |= static_cast<uint64_t>(Byte()) << (8 * k);
    return v;
  }
  ValuePtr New(Value::Kind kind) {
    if (++values_made_ > kMaxValues) Fail("more than " + std::to_string(kMaxValues) + " objects");
    auto v = std::make_shared<Value>();
    v->kind = kind;
    return v;
  }
  static ValuePtr Leaf(Value::Kind kind, bool b = false) {
    auto v = std::make_shared<Value>();
    v->kind = kind;
    v->b = b;
    return v;
  }
  void Push(ValuePtr v) {
    if (++pushes_ > kMaxPushes)
      Fail("more than " + std::to_string(kMaxPushes) + " stack operations");
    stack_.push_back(std::move(v));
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
    if (end == std::string_view::npos) Truncated();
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
    if (v->kind != kind)
      Fail("expected a " + Leaf(kind)->KindName() + ", found a " + v->KindName());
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
  void PushInt(int64_t i) {
    ValuePtr v = New(Value::Kind::kInt);
    v->i = i;
    Push(v);
  }
  void PushString(Value::Kind kind, uint64_t length) {
    if (length > data_.size() - pos_) {
      if (longer_than_allowed_) Truncated();
      Fail("truncated string");
    }
    ValuePtr v = New(kind);
    v->s = std::string(data_.substr(pos_, length));
    pos_ += length;
    Push(v);
  }
  void PushGlobal(const std::string& name, size_t at) {
    if (!AllowedGlobal(name)) {
      Fail("the global '" + name + "' at byte " + std::to_string(at) +
           " is not allowed (a checkpoint may name only torch's tensor rebuild functions, its "
           "storage types and "
           "collections.OrderedDict)");
    }
    ValuePtr v = New(Value::Kind::kGlobal);
    v->s = name;
    Push(v);
  }
  void Memo(uint64_t index) {
    if (memo_.size() >= kMaxMemo && !memo_.count(index))
      Fail("more than " + std::to_string(kMaxMemo) + " memo entries");
    memo_[index] = Top();
  }
  void PushMemo(uint64_t index) {
    const auto it = memo_.find(index);
    if (it == memo_.end()) Fail("memo entry missing");
    Push(it->second);
  }

  // Containers change only until they are put into another one (then they are sealed): a value
  // can then never come to contain itself (which shared pointers would never free), and a
  // container's depth, one more than its deepest item's, is final when it is sealed.
  const ValuePtr& Open(const ValuePtr& container) const {
    if (container->sealed) Fail("a " + container->KindName() + " is changed after it was used");
    return container;
  }
  void Adopt(const ValuePtr& container, const ValuePtr& item) {
    if (item == container) Fail("a " + container->KindName() + " inside itself");
    item->sealed = true;
    container->depth = std::max(container->depth, item->depth + 1);
    if (container->depth > kMaxDepth)
      Fail("nested deeper than " + std::to_string(kMaxDepth) + " levels");
  }
  void Append(const ValuePtr& container, const ValuePtr& item) {
    Adopt(container, item);
    container->items.push_back(item);
  }
  void AddPairs(const ValuePtr& dict, const std::vector<ValuePtr>& items) {
    if (items.size() % 2) Fail("odd number of dict items");
    for (size_t k = 0; k < items.size(); k += 2) {
      Adopt(dict, items[k]);
      Adopt(dict, items[k + 1]);
      dict->dict.emplace_back(items[k], items[k + 1]);
    }
  }

  std::vector<int64_t> IntTuple(const ValuePtr& v) {
    if (v->kind != Value::Kind::kTuple && v->kind != Value::Kind::kList) Fail("expected a tuple");
    std::vector<int64_t> out;
    for (const ValuePtr& item : v->items) {
      if (item->kind != Value::Kind::kInt) Fail("expected a tuple of ints");
      out.push_back(item->i);
    }
    return out;
  }

  ValuePtr Call(const ValuePtr& callable, const ValuePtr& args) {
    if (args->kind != Value::Kind::kTuple) Fail("REDUCE arguments are not a tuple");
    if (callable->kind != Value::Kind::kGlobal) Fail("a " + callable->KindName() + " is called");
    const std::string& name = callable->s;
    const std::vector<ValuePtr>& a = args->items;
    if (name == "collections.OrderedDict") {
      ValuePtr v = New(Value::Kind::kDict);
      if (!a.empty() && a[0]->kind == Value::Kind::kList) {  // OrderedDict([(k, v), ...])
        for (const ValuePtr& pair : a[0]->items) {
          if (pair->items.size() != 2) Fail("OrderedDict item is not a pair");
          AddPairs(v, pair->items);
        }
      }
      return v;
    }
    if (name == "torch._utils._rebuild_tensor_v2" || name == "torch._utils._rebuild_tensor") {
      if (a.size() < 4 || a[0]->kind != Value::Kind::kStorage || a[1]->kind != Value::Kind::kInt) {
        Fail("malformed " + name);
      }
      ValuePtr v = New(Value::Kind::kTensor);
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
    Fail(name + " cannot be called");  // a storage type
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
      Adopt(Open(target), state);
      for (const auto& [key, value] : state->dict) {
        if (key->kind == Value::Kind::kString) target->attributes[key->s] = value;
      }
    }
    // Other BUILD states (object __setstate__) carry nothing a checkpoint reader needs.
  }

  std::string_view data_;
  bool longer_than_allowed_;
  const std::string& source_;
  const PersistentLoad& persistent_load_;
  size_t pos_ = 0;
  size_t values_made_ = 0, pushes_ = 0;
  std::vector<ValuePtr> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<uint64_t, ValuePtr> memo_;
  // Immutable leaves, shared: a file of a million NONE opcodes holds one None.
  const ValuePtr none_ = Leaf(Value::Kind::kNone), true_ = Leaf(Value::Kind::kBool, true),
                 false_ = Leaf(Value::Kind::kBool, false);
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
