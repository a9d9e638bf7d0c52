#pragma once
// MCAP record vocabulary (https://mcap.dev/spec, major version 0): opcodes and
// the magic. Every record is <opcode u8><content length u64><content>, all
// integers little-endian, strings/bytes/maps/arrays prefixed by a u32 byte length
// (chunk records by a u64).
//
// CRCs (CRC-32/IEEE, crc32.hpp): a chunk's covers its uncompressed records; the
// data section CRC in Data End covers every byte from offset 0 (magic and Header
// included) up to the Data End record; the summary CRC in the Footer covers the
// summary start up to and including the Footer's summary_offset_start field.
#include <array>
#include <cstdint>

namespace carenav::hal::mcap {

inline constexpr std::array<unsigned char, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

inline constexpr std::size_t kRecordPrefix = 9;     ///< opcode + u64 length
inline constexpr std::size_t kMessageFixed = 22;    ///< channel u16, sequence u32, log/publish time u64
inline constexpr std::size_t kFooterContent = 20;   ///< summary_start, summary_offset_start, summary_crc

}  // namespace carenav::hal::mcap
