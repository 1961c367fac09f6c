// The CRC-32 of zip archives (zlib's), for checking the members we read against the checksum
// their archive stores: libzip checks it only when a read runs past a member's end.
#pragma once

#include <cstdint>
#include <string_view>

namespace monolss {

uint32_t Crc32(std::string_view bytes);

}  // namespace monolss
