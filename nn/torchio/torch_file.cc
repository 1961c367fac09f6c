#include "monolss/nn/torchio/torch_file.h"

#include <zip.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <set>

#include "monolss/core/crc32.h"
#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"
#include "monolss/nn/torchio/pickle_reader.h"

namespace monolss::torchio {
namespace {

using pickle::Value;
using pickle::ValuePtr;

[[noreturn]] void Fail(const std::string& source, const std::string& what) {
  throw Error(source + ": not a readable torch.save file: " + what);
}

bool IsZip(const std::string& bytes) { return bytes.size() >= 4 && bytes.compare(0, 4, "PK\x03\x04") == 0; }

std::string StringItem(const ValuePtr& tuple, size_t index, const std::string& source) {
  if (tuple->items.size() <= index || tuple->items[index]->kind != Value::Kind::kString) {
    Fail(source, "malformed storage reference");
  }
  return tuple->items[index]->s;
}

// A persistent id ('storage', storage_type, key, location, numel[, view_metadata]).
ValuePtr StorageFromPid(const ValuePtr& pid, const std::string& source, pickle::DType* dtype,
                        int64_t* numel) {
  if (pid->kind != Value::Kind::kTuple || pid->items.size() < 5 ||
      StringItem(pid, 0, source) != "storage") {
    Fail(source, "unsupported persistent id");
  }
  const ValuePtr& type = pid->items[1];
  if (type->kind != Value::Kind::kGlobal || !pickle::StorageDTypeFromName(type->s, dtype)) {
    Fail(source, "unknown storage type " + (type->kind == Value::Kind::kGlobal ? type->s : "?"));
  }
  if (pid->items[4]->kind != Value::Kind::kInt || pid->items[4]->i < 0 ||
      pid->items[4]->i > (int64_t{1} << 40)) {
    Fail(source, "malformed storage size");
  }
  *numel = pid->items[4]->i;
  auto storage = std::make_shared<Value>();
  storage->kind = Value::Kind::kStorage;
  storage->s = StringItem(pid, 2, source);
  storage->storage_dtype = *dtype;
  storage->i = *numel;
  return storage;
}

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};

// The largest file read as a checkpoint, and the largest object pickle in it (the official
// MonoLSS checkpoint: 86 MB, with a 40 KB pickle).
constexpr uintmax_t kMaxFileBytes = uintmax_t{4} << 30;
constexpr uint64_t kMaxPickleEntryBytes = uint64_t{64} << 20;

// Reads an entry of exactly `expected` bytes (a storage: its elements times their size), or of
// at most `limit` bytes when `expected` is negative. The size the entry's header declares is
// checked before anything is inflated, and nothing past it is ever inflated.
std::string ReadEntry(zip_t* archive, zip_int64_t index, size_t archive_size,
                      const std::string& source, int64_t expected, uint64_t limit = 0) {
  zip_stat_t st;
  if (zip_stat_index(archive, index, 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE)) {
    Fail(source, "cannot stat a zip entry");
  }
  if (expected >= 0 && st.size != static_cast<uint64_t>(expected)) {
    Fail(source, std::string("zip entry ") + st.name + " holds " + std::to_string(st.size) +
                     " bytes where its tensors need " + std::to_string(expected));
  }
  if (expected < 0 && st.size > limit) {
    Fail(source, std::string("zip entry ") + st.name + " declares " + std::to_string(st.size) +
                     " bytes, more than the " + std::to_string(limit) + " allowed");
  }
  // torch.save stores entries uncompressed; allow recompressed archives, but not a header
  // that claims far more data than the file could hold.
  if (st.size > 16 * static_cast<uint64_t>(archive_size) + (1u << 20)) {
    Fail(source, "zip entry larger than the archive could hold");
  }
  std::unique_ptr<zip_file_t, int (*)(zip_file_t*)> file(zip_fopen_index(archive, index, 0),
                                                          zip_fclose);
  if (!file) Fail(source, std::string("cannot open zip entry ") + st.name);
  std::string data(st.size, '\0');
  if (zip_fread(file.get(), data.data(), st.size) != static_cast<zip_int64_t>(st.size)) {
    Fail(source, std::string("truncated zip entry ") + st.name);
  }
  if ((st.valid & ZIP_STAT_CRC) && Crc32(data) != st.crc) {
    Fail(source, std::string("zip member ") + st.name + " fails its CRC check: the file is damaged");
  }
  return data;
}

// `src` (an archive in memory or a file, `archive_size` bytes) is owned from here on.
TorchFile ParseZip(zip_source_t* src, size_t archive_size, zip_error_t& error, const std::string& source) {
  std::unique_ptr<zip_t, ZipCloser> archive(zip_open_from_source(src, ZIP_RDONLY, &error));
  if (!archive) {
    zip_source_free(src);
    const std::string reason = zip_error_strerror(&error);
    zip_error_fini(&error);  // frees the message
    Fail(source, "corrupt zip (" + reason + ")");
  }
  zip_error_fini(&error);
  std::string prefix;
  zip_int64_t pickle_index = -1;
  std::set<std::string> names;
  const zip_int64_t entries = zip_get_num_entries(archive.get(), 0);
  for (zip_int64_t k = 0; k < entries; ++k) {
    const std::string name = zip_get_name(archive.get(), k, 0) ? zip_get_name(archive.get(), k, 0) : "";
    // Two entries of one name: which one a reader takes is up to the reader.
    if (!names.insert(name).second) Fail(source, "the zip holds two entries named " + name);
    const std::string suffix = "data.pkl";
    if (pickle_index < 0 && name.size() >= suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      pickle_index = k;
      prefix = name.substr(0, name.size() - suffix.size());
    }
  }
  if (pickle_index < 0) Fail(source, "no data.pkl in the zip");
  // Newer torch records the byte order of the storages; ours are read as little-endian.
  const zip_int64_t byteorder = zip_name_locate(archive.get(), (prefix + "byteorder").c_str(), 0);
  if (byteorder >= 0) {
    const std::string order = ReadEntry(archive.get(), byteorder, archive_size, source, -1, 16);
    if (order != "little")
      Fail(source, "storages in '" + order + "' byte order (only little-endian is read)");
  }
  const std::string pickle_bytes =
      ReadEntry(archive.get(), pickle_index, archive_size, source, -1, kMaxPickleEntryBytes);

  TorchFile file;
  file.format = TorchFile::Format::kZip;
  const pickle::PersistentLoad load = [&](const ValuePtr& pid) {
    pickle::DType dtype;
    int64_t numel;
    ValuePtr storage = StorageFromPid(pid, source, &dtype, &numel);
    if (!file.storages.count(storage->s)) {
      const std::string entry = prefix + "data/" + storage->s;
      const zip_int64_t index = zip_name_locate(archive.get(), entry.c_str(), 0);
      if (index < 0) Fail(source, "missing storage " + entry);
      TorchStorage& st = file.storages[storage->s];
      st.dtype = dtype;
      st.numel = numel;
      st.bytes =
          ReadEntry(archive.get(), index, archive_size, source, numel * pickle::ElementSize(dtype));
    }
    return storage;
  };
  file.root = pickle::Unpickle(pickle_bytes, source + ":data.pkl", load).value;
  return file;
}

TorchFile ParseLegacy(const std::string& bytes, const std::string& source) {
  std::string_view rest(bytes);
  const auto next = [&](const pickle::PersistentLoad& load) {
    const pickle::Unpickled u = pickle::Unpickle(rest, source, load);
    rest.remove_prefix(u.bytes_consumed);
    return u.value;
  };
  const ValuePtr magic = next(nullptr);
  static const char kMagic[] = "\x6c\xfc\x9c\x46\xf9\x20\x6a\xa8\x50\x19";
  if (magic->kind != Value::Kind::kInt || magic->s != std::string(kMagic, 10)) {
    Fail(source, "neither a zip nor a legacy torch.save file (bad magic number)");
  }
  const ValuePtr protocol = next(nullptr);
  if (protocol->kind != Value::Kind::kInt || protocol->i != 1001) {
    Fail(source, "unsupported legacy protocol version");
  }
  const ValuePtr system = next(nullptr);  // byte order and type sizes
  const ValuePtr little_endian = system->Get("little_endian");
  if (little_endian && !(little_endian->kind == Value::Kind::kBool && little_endian->b)) {
    Fail(source, "written on a big-endian machine (only little-endian storages are read)");
  }

  TorchFile file;
  file.format = TorchFile::Format::kLegacy;
  file.root = next([&](const ValuePtr& pid) -> ValuePtr {
    if (pid->kind == Value::Kind::kTuple && !pid->items.empty() &&
        pid->items[0]->kind == Value::Kind::kString && pid->items[0]->s == "module") {
      return std::make_shared<Value>();  // the source code of a pickled module: not needed
    }
    pickle::DType dtype;
    int64_t numel;
    ValuePtr storage = StorageFromPid(pid, source, &dtype, &numel);
    if (pid->items.size() > 5 && pid->items[5]->kind != Value::Kind::kNone) {
      Fail(source, "storage views (torch < 1.0) are not supported");
    }
    TorchStorage& st = file.storages[storage->s];
    st.dtype = dtype;
    st.numel = numel;
    return storage;
  });
  const ValuePtr keys = next(nullptr);
  if (keys->kind != Value::Kind::kList) Fail(source, "missing storage key list");
  for (const ValuePtr& key : keys->items) {
    if (key->kind != Value::Kind::kString || !file.storages.count(key->s)) {
      Fail(source, "storage key list names an unknown storage");
    }
    TorchStorage& st = file.storages[key->s];
    if (rest.size() < 8) Fail(source, "truncated storage header");
    int64_t numel = 0;
    std::memcpy(&numel, rest.data(), 8);
    rest.remove_prefix(8);
    if (numel != st.numel || numel < 0 || numel > static_cast<int64_t>(rest.size())) {
      Fail(source, "truncated or inconsistent storage " + key->s);
    }
    const int64_t size = numel * pickle::ElementSize(st.dtype);
    if (static_cast<int64_t>(rest.size()) < size) {
      Fail(source, "truncated or inconsistent storage " + key->s);
    }
    st.bytes.assign(rest.data(), size);
    rest.remove_prefix(size);
  }
  for (const auto& [key, st] : file.storages) {
    if (static_cast<int64_t>(st.bytes.size()) != st.numel * pickle::ElementSize(st.dtype)) {
      Fail(source, "storage " + key + " has no data");
    }
  }
  return file;
}

template <typename T>
double Load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return static_cast<double>(v);
}

}  // namespace

TorchFile ParseTorchFile(const std::string& bytes, const std::string& source) {
  if (!IsZip(bytes)) return ParseLegacy(bytes, source);
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  if (!src) Fail(source, "cannot read the zip");
  return ParseZip(src, bytes.size(), error, source);
}

// A zip file is read entry by entry from the file (a checkpoint is not held twice in memory).
TorchFile ReadTorchFile(const std::string& path) {
  if (const std::string problem = SpecialFileProblem(path); !problem.empty()) Fail(path, problem);
  std::error_code size_error;
  const uintmax_t size = std::filesystem::file_size(path, size_error);
  if (!size_error && size > kMaxFileBytes) {
    Fail(path, std::to_string(size) + " bytes, more than the " +
                   std::to_string(kMaxFileBytes >> 30) + " GB a checkpoint may take");
  }
  std::string magic(4, '\0');
  if (std::FILE* f = size_error ? nullptr : std::fopen(path.c_str(), "rb")) {
    magic.resize(std::fread(magic.data(), 1, 4, f));
    std::fclose(f);
  }
  if (!IsZip(magic)) return ParseTorchFile(ReadTextFile(path), path);
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* src = zip_source_file_create(path.c_str(), 0, -1, &error);
  if (!src) {
    zip_error_fini(&error);
    Fail(path, "cannot read the zip");
  }
  return ParseZip(src, size, error, path);
}

double TensorElement(const TorchFile& file, const pickle::TensorRef& tensor, int64_t index) {
  const TorchStorage& st = file.storages.at(tensor.storage_key);
  int64_t offset = tensor.storage_offset;
  for (int d = static_cast<int>(tensor.sizes.size()) - 1; d >= 0; --d) {
    offset += (index % tensor.sizes[d]) * tensor.strides[d];
    index /= tensor.sizes[d];
  }
  const char* p = st.bytes.data() + offset * pickle::ElementSize(st.dtype);
  switch (st.dtype) {
    case pickle::DType::kFloat32: return Load<float>(p);
    case pickle::DType::kFloat64: return Load<double>(p);
    case pickle::DType::kInt64: return Load<int64_t>(p);
    case pickle::DType::kInt32: return Load<int32_t>(p);
    case pickle::DType::kInt16: return Load<int16_t>(p);
    case pickle::DType::kInt8: return Load<int8_t>(p);
    case pickle::DType::kUInt8: return Load<uint8_t>(p);
    case pickle::DType::kBool: return Load<uint8_t>(p);
    case pickle::DType::kFloat16:
    case pickle::DType::kBFloat16: {
      uint16_t h;
      std::memcpy(&h, p, 2);
      if (st.dtype == pickle::DType::kBFloat16) {
        const uint32_t bits = static_cast<uint32_t>(h) << 16;
        float f;
        std::memcpy(&f, &bits, 4);
        return f;
      }
      const int exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
      const double sign = (h >> 15) ? -1 : 1;
      if (exponent == 0) return sign * std::ldexp(mantissa, -24);
      if (exponent == 31) return mantissa ? NAN : sign * INFINITY;
      return sign * std::ldexp(mantissa + 1024, exponent - 25);
    }
  }
  return 0;
}

}  // namespace monolss::torchio
