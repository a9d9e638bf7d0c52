#pragma once
// A small CANopen object dictionary for the drive emulator: fixed entries of 1, 2
// or 4 bytes with access rights and a PDO-mappable flag, stored as raw 32-bit
// values. Entries are added before start; lookups and writes never allocate.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace carenav::hal::can {

enum class OdAccess : std::uint8_t {
  kReadOnly,   ///< the device updates it; SDO writes abort 0x06010002
  kReadWrite,
  kWriteOnly,  ///< SDO reads abort 0x06010001
  kConst,      ///< read-only and never changed by the device
};

struct OdEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t size = 4;  ///< bytes: 1, 2 or 4
  OdAccess access = OdAccess::kReadWrite;
  bool pdo_mappable = false;
  std::uint32_t value = 0;          ///< raw little-endian value (signed types two's complement)
  std::uint32_t default_value = 0;  ///< restored by the NMT resets
};

class ObjectDictionary {
 public:
  explicit ObjectDictionary(std::size_t capacity = 96) { entries_.reserve(capacity); }  // not real-time safe

  /// Adds an entry; throws std::logic_error on a duplicate, a size not in {1, 2, 4}
  /// or a full dictionary. Not real-time safe (start-up only).
  void add(std::uint16_t index, std::uint8_t subindex, std::uint8_t size, OdAccess access, bool pdo_mappable,
           std::uint32_t default_value);

  /// Real-time safe lookups (linear over a few dozen entries).
  const OdEntry* find(std::uint16_t index, std::uint8_t subindex) const;
  OdEntry* find(std::uint16_t index, std::uint8_t subindex);
  bool has_index(std::uint16_t index) const;

  /// SDO read rules: 0 or the abort code (no object, no sub-index, write-only). Real-time safe.
  std::uint32_t check_read(std::uint16_t index, std::uint8_t subindex) const;
  /// SDO write rules: existence, access and length (`size` 0 = not indicated).
  /// 0 or the abort code; the value itself is the device's to check. Real-time safe.
  std::uint32_t check_write(std::uint16_t index, std::uint8_t subindex, std::uint8_t size) const;

  /// Device-side access without rights checks (0 for a missing entry). Real-time safe.
  std::uint32_t get(std::uint16_t index, std::uint8_t subindex) const;
  std::int32_t get_signed(std::uint16_t index, std::uint8_t subindex) const;
  void set(std::uint16_t index, std::uint8_t subindex, std::uint32_t value);

  /// Restores the default of every entry with index in [first, last]. Real-time safe.
  void reset_range(std::uint16_t first, std::uint16_t last);

  const std::vector<OdEntry>& entries() const { return entries_; }

 private:
  std::vector<OdEntry> entries_;
};

}  // namespace carenav::hal::can
