#pragma once
// Little-endian encoding into a byte vector and bounds-checked decoding from a
// span (private to hal/src/log). Host byte order is checked to be little-endian.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

namespace carenav::hal::mcap {

static_assert(std::endian::native == std::endian::little, "MCAP encoding below assumes a little-endian host");

template <class T>
inline void put(std::vector<std::byte>& out, T v) {
  const std::size_t n = out.size();
  out.resize(n + sizeof(T));
  std::memcpy(out.data() + n, &v, sizeof(T));
}
inline void put_bytes(std::vector<std::byte>& out, const void* data, std::size_t size) {
  const std::size_t n = out.size();
  out.resize(n + size);
  if (size > 0) std::memcpy(out.data() + n, data, size);
}
/// u32 length-prefixed string (MCAP String, and uint32 length-prefixed Bytes).
inline void put_string(std::vector<std::byte>& out, std::string_view s) {
  put(out, static_cast<std::uint32_t>(s.size()));
  put_bytes(out, s.data(), s.size());
}
/// Overwrites a u32 at `at` (for length prefixes of maps and arrays).
inline void patch_u32(std::vector<std::byte>& out, std::size_t at, std::uint32_t v) {
  std::memcpy(out.data() + at, &v, sizeof v);
}
inline void put_record_prefix(std::vector<std::byte>& out, std::uint8_t op, std::uint64_t length) {
  put(out, op);
  put(out, length);
}

/// Reads fields from one record's content; any read past the end sets ok = false
/// and returns zeros, so a parser checks ok once at the end.
class Cursor {
 public:
  explicit Cursor(std::span<const std::byte> data) : data_(data) {}

  template <class T>
  T get() {
    T v{};
    if (!take(sizeof(T))) return v;
    std::memcpy(&v, data_.data() + pos_ - sizeof(T), sizeof(T));
    return v;
  }
  std::string_view get_string() {
    const auto n = get<std::uint32_t>();
    if (!take(n)) return {};
    return {reinterpret_cast<const char*>(data_.data() + pos_ - n), n};
  }
  std::span<const std::byte> get_span(std::uint64_t n) {
    if (!take(n)) return {};
    return data_.subspan(pos_ - n, n);
  }
  std::span<const std::byte> rest() {
    const auto r = data_.subspan(pos_);
    pos_ = data_.size();
    return r;
  }
  bool ok() const { return ok_; }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }

 private:
  bool take(std::uint64_t n) {
    if (!ok_ || n > data_.size() - pos_) {
      ok_ = false;
      return false;
    }
    pos_ += static_cast<std::size_t>(n);
    return true;
  }
  std::span<const std::byte> data_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace carenav::hal::mcap
