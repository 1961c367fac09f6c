#include "monolss/core/crc32.h"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "monolss/core/error.h"

namespace monolss {

uint32_t Crc32(std::string_view bytes, uint32_t previous) {
  uLong crc = previous;
  while (!bytes.empty()) {  // zlib takes at most a uInt at a time
    const size_t n = std::min<size_t>(bytes.size(), 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(n));
    bytes.remove_prefix(n);
  }
  return static_cast<uint32_t>(crc);
}

uint32_t FileCrc32(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw Error(path + ": cannot open file for reading");
  std::vector<char> buffer(1 << 20);
  uint32_t crc = 0;
  size_t got = 0;
  while ((got = std::fread(buffer.data(), 1, buffer.size(), file)) > 0) crc = Crc32({buffer.data(), got}, crc);
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) throw Error(path + ": read error");
  return crc;
}

}  // namespace monolss
