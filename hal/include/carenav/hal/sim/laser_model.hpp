#pragma once
// The simulated 2-D laser: exact ray casting against the map and people's legs,
// Gaussian range noise, dropouts.
#include <cstdint>
#include <span>
#include <vector>

#include "carenav/core/pose.hpp"
#include "carenav/core/random.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/grid_raycaster.hpp"
#include "carenav/hal/sim/person.hpp"
#include "carenav/hal/sim/ziggurat.hpp"

namespace carenav::hal::sim {

struct LaserModelConfig {
  int beams = 1081;
  /// deg, centred on the laser's x axis. Below 360° the beams span it end to end
  /// (increment fov / (beams − 1)); at 360° the increment is fov / beams.
  double fov_deg = 270.0;
  double range_min = 0.05;            ///< m, closer returns are reported as NaN
  double range_max = 30.0;            ///< m, nothing within → +inf
  double rate_hz = 40.0;              ///< Hz, scan rate (used by the scheduler, not by the model)
  double noise_sigma = 0.01;          ///< m, Gaussian range noise
  double dropout_probability = 0.002; ///< per beam, returns NaN
  Pose2 X_base_laser{0.20, 0.0, 0.0};

  void validate(Validator& v) const;
};

class LaserModel {
 public:
  /// Precomputes beam directions and the map's clearance field. Not real-time safe.
  LaserModel(const LaserModelConfig& cfg, const PersonBodyConfig& body, const OccupancyGrid& map);

  /// A scan with `ranges` sized to the beam count and the geometry filled in. Not real-time safe.
  LaserScan make_scan_prototype() const;

  /// Fills out.ranges for the base at X_map_base, with the active people's legs
  /// as occluders. The random draws do not depend on what the beams hit (dropout
  /// gaps, then one normal per beam if noise_sigma > 0), so the noise stream is the
  /// same whatever the scene. A non-finite pose gives all-NaN ranges. Leaves stamp
  /// and seq alone. Real-time safe when `out` comes from make_scan_prototype().
  void scan(const Pose2& X_map_base, std::span<const PersonState> people, Rng& rng, const ZigguratNormal& normal,
            LaserScan& out);

  /// Noise-free range of beam i (m, +inf for no return) from the last scan(). For tests.
  float true_range(std::size_t i) const { return true_range_[i]; }
  const LaserModelConfig& config() const { return cfg_; }
  const GridRaycaster& raycaster() const { return caster_; }

 private:
  void cast_legs(const Pose2& X_map_laser, std::span<const PersonState> people);
  /// Index of the next dropped beam at or after `from` (SIZE_MAX for none this scan).
  std::size_t next_dropout(Rng& rng, std::size_t from) const;

  LaserModelConfig cfg_;
  PersonBodyConfig body_;
  GridRaycaster caster_;
  double angle_min_ = 0.0, angle_increment_ = 0.0;
  std::vector<double> cos_, sin_;      ///< beam directions in the laser frame
  std::vector<double> dir_x_, dir_y_;  ///< scratch: beam directions in the map frame
  std::vector<double> inv_x_, inv_y_;  ///< scratch: their reciprocals
  std::vector<float> true_range_;      ///< scratch: legs first, then min with the map
  double inv_log_keep_ = 0.0;          ///< 1 / ln(1 − dropout_probability)
};

}  // namespace carenav::hal::sim
