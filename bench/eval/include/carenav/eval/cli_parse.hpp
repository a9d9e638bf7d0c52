#pragma once
// Command-line value parsing shared by carenav-eval's subcommands: a value is the
// whole argument or an error, never a prefix ("3x" is not 3), and floating-point
// values must be finite.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

namespace carenav::eval {

/// Parses all of `s` as a number of type T (an integer type rejects a sign it cannot hold).
template <class T>
bool parse_number(const std::string& s, T& out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  T value{};
  const auto r = std::from_chars(s.data(), end, value);
  if (r.ec != std::errc() || r.ptr != end) return false;
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) return false;
  }
  out = value;
  return true;
}

/// "a,b,,c" → {"a", "b", "", "c"}; "" → {""}.
inline std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at <= s.size()) {
    const std::size_t comma = std::min(s.find(',', at), s.size());
    out.push_back(s.substr(at, comma - at));
    at = comma + 1;
  }
  return out;
}

}  // namespace carenav::eval
