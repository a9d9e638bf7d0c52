#include "carenav/hal/can/object_dictionary.hpp"

#include <stdexcept>

#include "carenav/hal/can/canopen_codec.hpp"

namespace carenav::hal::can {

void ObjectDictionary::add(std::uint16_t index, std::uint8_t subindex, std::uint8_t size, OdAccess access,
                           bool pdo_mappable, std::uint32_t default_value) {
  if (size != 1 && size != 2 && size != 4) throw std::logic_error("object dictionary: entry size must be 1, 2 or 4");
  if (find(index, subindex) != nullptr) throw std::logic_error("object dictionary: duplicate entry");
  if (entries_.size() == entries_.capacity()) throw std::logic_error("object dictionary: capacity exhausted");
  const std::uint32_t mask = size == 4 ? 0xFFFFFFFFu : (1u << (8u * size)) - 1u;
  entries_.push_back({index, subindex, size, access, pdo_mappable, default_value & mask, default_value & mask});
}

const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t subindex) const {
  for (const OdEntry& e : entries_)
    if (e.index == index && e.subindex == subindex) return &e;
  return nullptr;
}

OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t subindex) {
  for (OdEntry& e : entries_)
    if (e.index == index && e.subindex == subindex) return &e;
  return nullptr;
}

bool ObjectDictionary::has_index(std::uint16_t index) const {
  for (const OdEntry& e : entries_)
    if (e.index == index) return true;
  return false;
}

std::uint32_t ObjectDictionary::check_read(std::uint16_t index, std::uint8_t subindex) const {
  const OdEntry* e = find(index, subindex);
  if (e == nullptr) return has_index(index) ? sdo_abort::kNoSubindex : sdo_abort::kNoObject;
  if (e->access == OdAccess::kWriteOnly) return sdo_abort::kWriteOnly;
  return 0;
}

std::uint32_t ObjectDictionary::check_write(std::uint16_t index, std::uint8_t subindex, std::uint8_t size) const {
  const OdEntry* e = find(index, subindex);
  if (e == nullptr) return has_index(index) ? sdo_abort::kNoSubindex : sdo_abort::kNoObject;
  if (e->access == OdAccess::kReadOnly || e->access == OdAccess::kConst) return sdo_abort::kReadOnly;
  if (size != 0 && size != e->size) return sdo_abort::kLength;
  return 0;
}

std::uint32_t ObjectDictionary::get(std::uint16_t index, std::uint8_t subindex) const {
  const OdEntry* e = find(index, subindex);
  return e == nullptr ? 0 : e->value;
}

std::int32_t ObjectDictionary::get_signed(std::uint16_t index, std::uint8_t subindex) const {
  const OdEntry* e = find(index, subindex);
  return e == nullptr ? 0 : sign_extend(e->value, e->size);
}

void ObjectDictionary::set(std::uint16_t index, std::uint8_t subindex, std::uint32_t value) {
  OdEntry* e = find(index, subindex);
  if (e == nullptr) return;
  e->value = e->size == 4 ? value : value & ((1u << (8u * e->size)) - 1u);
}

void ObjectDictionary::reset_range(std::uint16_t first, std::uint16_t last) {
  for (OdEntry& e : entries_)
    if (e.index >= first && e.index <= last) e.value = e.default_value;
}

}  // namespace carenav::hal::can
