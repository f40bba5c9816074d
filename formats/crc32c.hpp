#pragma once
// CRC32C (Castagnoli), the checksum of the record framing.  Debian 12 packages no CRC32C
// library (zlib's crc32 is the other polynomial, abseil's crc arrived after 20220623), so it is
// here: SSE4.2's crc32 instruction when the CPU has it, a slicing table otherwise.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace explica::formats {

std::uint32_t crc32c_extend(std::uint32_t crc, const void* data, std::size_t size);
inline std::uint32_t crc32c(const void* data, std::size_t size) { return crc32c_extend(0, data, size); }
inline std::uint32_t crc32c(std::string_view bytes) { return crc32c(bytes.data(), bytes.size()); }

// As in TFRecord and LevelDB: a CRC stored next to the data it covers is masked, so that the
// CRC of a string that contains CRCs stays informative.
inline std::uint32_t mask_crc(std::uint32_t crc) { return ((crc >> 15) | (crc << 17)) + 0xa282ead8u; }

}  // namespace explica::formats
