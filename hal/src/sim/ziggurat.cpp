#include "carenav/hal/sim/ziggurat.hpp"

#include <cmath>

namespace carenav::hal::sim {
namespace {

// Right edge of the base layer and common layer area for 256 layers (Marsaglia &
// Tsang 2000, "The ziggurat method for generating random variables").
constexpr double kR = 3.6541528853610088;
constexpr double kArea = 4.92867323399e-3;

double density(double x) { return std::exp(-0.5 * x * x); }

}  // namespace

ZigguratNormal::ZigguratNormal() {
  x_[0] = kArea / density(kR);
  x_[1] = kR;
  for (std::size_t i = 1; i + 1 < static_cast<std::size_t>(kLayers); ++i) {
    // Layer i spans y in [f(x_i), f(x_{i+1})] with width x_i and area kArea.
    const double y = density(x_[i]) + kArea / x_[i];
    x_[i + 1] = y < 1.0 ? std::sqrt(-2.0 * std::log(y)) : 0.0;
  }
  x_[kLayers] = 0.0;
  for (std::size_t i = 0; i <= static_cast<std::size_t>(kLayers); ++i) f_[i] = density(x_[i]);
  for (std::size_t i = 0; i < static_cast<std::size_t>(kLayers); ++i) ratio_[i] = x_[i + 1] / x_[i];
  ratio_[0] = kR / x_[0];
}

double ZigguratNormal::slow_path(Rng& rng, std::size_t layer, double u) const {
  if (layer == 0) {
    // Tail beyond kR (Marsaglia 1964): exponential proposals, accepted by a second one.
    for (;;) {
      const double e1 = -std::log(1.0 - rng.uniform()) / kR;
      const double e2 = -std::log(1.0 - rng.uniform());
      if (2.0 * e2 > e1 * e1) return kR + e1;
    }
  }
  // Wedge between x_{i+1} and x_i: accept under the density.
  const double x = u * x_[layer];
  const double y = f_[layer] + rng.uniform() * (f_[layer + 1] - f_[layer]);
  return y < density(x) ? x : -1.0;
}

}  // namespace carenav::hal::sim
