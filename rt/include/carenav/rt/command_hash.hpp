#pragma once
// FNV-1a over the exact bytes of every command: two runs are byte-identical
// exactly when their hashes agree (up to the usual 64-bit collision odds).
#include <bit>
#include <cstdint>

namespace carenav::rt {

class CommandHash {
 public:
  void add(std::uint64_t word) {
    for (int i = 0; i < 8; ++i) {
      h_ ^= (word >> (8 * i)) & 0xffU;
      h_ *= 0x100000001b3ULL;
    }
  }
  void add(double x) { add(std::bit_cast<std::uint64_t>(x)); }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

}  // namespace carenav::rt
