#include "carenav/hal/sim/people_oracle.hpp"

#include <cmath>

namespace carenav::hal::sim {
namespace {

bool non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

const PeopleOracleConfig& validated(const PeopleOracleConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "PeopleOracleConfig");
  return c;
}

}  // namespace

void PeopleOracleConfig::validate(Validator& v) const {
  v.check(non_negative(sigma_xy) && sigma_xy <= 10.0, "sigma_xy", sigma_xy, "must be in [0, 10] m");
  v.check(non_negative(sigma_v) && sigma_v <= 10.0, "sigma_v", sigma_v, "must be in [0, 10] m/s");
  v.check(std::isfinite(range) && range > 0.0, "range", range, "must be finite and > 0 (m)");
  v.check(dropout_probability >= 0.0 && dropout_probability <= 1.0, "dropout_probability", dropout_probability,
          "must be a probability in [0, 1]");
}

PeopleOracle::PeopleOracle(const PeopleOracleConfig& cfg, std::uint64_t seed)
    : cfg_(validated(cfg)), rng_(Rng(seed).fork(kStream)) {}

void PeopleOracle::observe(std::span<const PersonState> people, const Pose2& X_map_base, TimeNs now,
                           PeopleObservation& out) {
  out.stamp = now;
  out.seq = ++seq_;
  const double sxy = cfg_.sigma_xy, sv = cfg_.sigma_v;
  const double vxy = sxy * sxy, vv = sv * sv;
  const double range2 = cfg_.range * cfg_.range;
  const Eigen::Vector2d robot = X_map_base.translation();
  std::uint32_t n = 0;
  for (const PersonState& p : people) {
    if (!p.active || !p.p_map.allFinite() || !p.v_map.allFinite()) continue;
    if (!((p.p_map - robot).squaredNorm() <= range2)) continue;
    if (cfg_.dropout_probability > 0.0 && rng_.uniform() < cfg_.dropout_probability) {
      ++dropped_;
      continue;
    }
    if (n == out.people.size()) {
      ++truncated_;
      continue;
    }
    PersonEstimate& e = out.people[n++];
    e.id = p.id;
    e.p_map = {p.p_map.x() + sxy * normal_(rng_), p.p_map.y() + sxy * normal_(rng_)};
    e.v_map = {p.v_map.x() + sv * normal_(rng_), p.v_map.y() + sv * normal_(rng_)};
    e.cov.setZero();
    e.cov.diagonal() << vxy, vxy, vv, vv;
    e.radius = p.radius;
  }
  out.count = n;
}

}  // namespace carenav::hal::sim
