// The CRC-32 of zip archives (zlib's), for checking the members we read against the checksum
// their archive stores (libzip checks it only when a read runs past a member's end), and for
// recognising a file again (a submission's weights).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace monolss {

// `previous` continues a CRC over bytes that came before (0 to start).
uint32_t Crc32(std::string_view bytes, uint32_t previous = 0);

// The CRC-32 of a whole file, read in pieces; throws Error naming it when it cannot be read.
uint32_t FileCrc32(const std::string& path);

}  // namespace monolss
