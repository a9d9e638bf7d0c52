#pragma once
// Row-major grid helpers private to the obstacle layer: scrolling and change spans.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstddef>
#include <cstring>
#include <type_traits>

namespace carenav::estimation::detail {

/// new(x, y) = old(x + dx, y + dy) where that is inside the grid, else `fill`.
/// Requires |dx| < width and |dy| < height. Rows are visited in the order that
/// reads each source row before it is overwritten.
template <class T>
void shift_grid(T* data, int width, int height, int dx, int dy, T fill) {
  static_assert(std::is_trivially_copyable_v<T>);
  const auto w = static_cast<std::size_t>(width);
  const int keep = width - (dx < 0 ? -dx : dx);
  const int dst_x = dx < 0 ? -dx : 0;  // first destination column that receives data
  const int src_x = dx > 0 ? dx : 0;
  auto do_row = [&](int y) {
    T* dst = data + static_cast<std::size_t>(y) * w;
    const int sy = y + dy;
    if (sy < 0 || sy >= height) {
      std::fill(dst, dst + w, fill);
      return;
    }
    const T* src = data + static_cast<std::size_t>(sy) * w;
    std::memmove(dst + dst_x, src + src_x, static_cast<std::size_t>(keep) * sizeof(T));
    std::fill(dst, dst + dst_x, fill);
    std::fill(dst + dst_x + keep, dst + w, fill);
  };
  if (dy >= 0) {
    for (int y = 0; y < height; ++y) do_row(y);
  } else {
    for (int y = height - 1; y >= 0; --y) do_row(y);
  }
}

inline std::uint64_t load8(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

/// [lo, hi) spanning the bytes where a and b differ; lo == hi == 0 when equal.
inline void differing_span(const std::uint8_t* a, const std::uint8_t* b, int n, int& lo, int& hi) {
  lo = hi = 0;
  int i = 0;
  int first = -1;
  if constexpr (std::endian::native == std::endian::little) {
    for (; i + 8 <= n; i += 8) {
      const std::uint64_t x = load8(a + i) ^ load8(b + i);
      if (x != 0) {
        first = i + std::countr_zero(x) / 8;
        break;
      }
    }
  }
  if (first < 0) {
    for (; i < n; ++i) {
      if (a[i] != b[i]) {
        first = i;
        break;
      }
    }
  }
  if (first < 0) return;
  int j = n;
  if constexpr (std::endian::native == std::endian::little) {
    for (; j - 8 >= first; j -= 8) {
      const std::uint64_t x = load8(a + j - 8) ^ load8(b + j - 8);
      if (x != 0) {
        lo = first;
        hi = j - 8 + (63 - std::countl_zero(x)) / 8 + 1;
        return;
      }
    }
  }
  for (int k = j - 1; k >= first; --k) {
    if (a[k] != b[k]) {
      lo = first;
      hi = k + 1;
      return;
    }
  }
}

}  // namespace carenav::estimation::detail
