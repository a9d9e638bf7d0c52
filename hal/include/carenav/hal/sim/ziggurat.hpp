#pragma once
// A fast standard-normal sampler on top of carenav::Rng (Marsaglia–Tsang
// ziggurat, 256 layers). Rng::normal() (Box–Muller) costs a log, a sqrt and a
// sin/cos per pair, too slow for 1081 noisy beams per scan; this takes one
// 64-bit draw in ~99 % of calls. Deterministic: the same Rng state gives the same
// value on every run.
#include <array>
#include <cstdint>

#include "carenav/core/random.hpp"

namespace carenav::hal::sim {

class ZigguratNormal {
 public:
  /// Builds the layer tables. Not real-time safe (call at construction).
  ZigguratNormal();

  /// One N(0, 1) sample drawn from `rng`. Real-time safe.
  double operator()(Rng& rng) const {
    for (;;) {
      const std::uint64_t b = rng.next_u64();
      const std::size_t i = static_cast<std::size_t>(b & 0xFFu);
      const bool negative = ((b >> 8) & 1u) != 0u;
      const double u = static_cast<double>(b >> 11) * 0x1.0p-53;  // [0, 1)
      if (u < ratio_[i]) {
        const double x = u * x_[i];
        return negative ? -x : x;
      }
      const double x = slow_path(rng, i, u);
      if (x >= 0.0) return negative ? -x : x;  // < 0 means "rejected, draw again"
    }
  }

  static constexpr int kLayers = 256;

 private:
  double slow_path(Rng& rng, std::size_t layer, double u) const;

  std::array<double, kLayers + 1> x_{};   ///< layer right edges, x_[0] = base strip width incl. tail
  std::array<double, kLayers + 1> f_{};   ///< exp(-x²/2) at x_
  std::array<double, kLayers> ratio_{};   ///< x_[i+1] / x_[i]: fast-accept threshold
};

}  // namespace carenav::hal::sim
