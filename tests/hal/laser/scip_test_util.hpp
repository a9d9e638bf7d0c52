#pragma once
// Reference SCIP helpers written from the specification's rules, independent of
// the code under test, to build expected bytes.
#include <cstdint>
#include <string>
#include <vector>

namespace carenav::hal::laser::testref {

inline char checksum(const std::string& s) {
  unsigned sum = 0;
  for (char c : s) sum += static_cast<unsigned char>(c);
  return static_cast<char>((sum & 0x3Fu) + 0x30u);
}

inline std::string encode(std::uint32_t v, int width) {
  std::string s(static_cast<std::size_t>(width), '0');
  for (int i = width - 1; i >= 0; --i) {
    s[static_cast<std::size_t>(i)] = static_cast<char>('0' + (v & 0x3Fu));
    v >>= 6;
  }
  return s;
}

inline std::string line(const std::string& body) { return body + checksum(body) + "\n"; }

/// A scan reply built by hand: echo, status, timestamp, data in 64-char lines.
inline std::string scan_reply(const std::string& echo, const std::string& status, std::uint32_t ts,
                              const std::vector<std::uint32_t>& values, int width) {
  std::string r = echo + "\n" + line(status) + line(encode(ts, 4));
  std::string data;
  for (auto v : values) data += encode(v, width);
  for (std::size_t i = 0; i < data.size(); i += 64) r += line(data.substr(i, 64));
  return r + "\n";
}

}  // namespace carenav::hal::laser::testref
