#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum MCAP uses for
// chunks, the data section and the summary. A table implementation of our own
// rather than zlib's crc32: it is a few lines, keeps hal free of another link
// dependency that scripts/setup.sh does not install, and runs at several hundred
// MB/s (slicing by 8), far above what the log writer produces.
#include <cstddef>
#include <cstdint>
#include <span>

namespace carenav::hal {

/// Running CRC-32: start from kCrc32Init, update, then crc32_final().
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFu;
/// Feeds bytes into a running (not yet finalised) CRC. Real-time safe.
std::uint32_t crc32_update(std::uint32_t state, const void* data, std::size_t size) noexcept;
inline std::uint32_t crc32_final(std::uint32_t state) noexcept { return state ^ 0xFFFFFFFFu; }
/// CRC-32 of one buffer (crc32("123456789") == 0xCBF43926). Real-time safe.
inline std::uint32_t crc32(const void* data, std::size_t size) noexcept {
  return crc32_final(crc32_update(kCrc32Init, data, size));
}

}  // namespace carenav::hal
