#include "carenav/planning/prediction/velocity_history.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace carenav::planning {

VelocityHistory::VelocityHistory(double lag_s, int max_people, double max_speed)
    : lag_s_(lag_s), max_speed_(max_speed), max_people_(std::max(max_people, 0)) {
  if (!(lag_s > 0.0) || !std::isfinite(lag_s) || !(max_speed > 0.0)) {
    throw std::invalid_argument("VelocityHistory: lag_s and max_speed must be finite and > 0");
  }
  forget_ns_ = from_seconds(2.0 * lag_s_);
  slots_.resize(static_cast<std::size_t>(2 * max_people_));
  samples_.resize(slots_.size() * kRing);
}

int VelocityHistory::find(std::uint32_t id) const {
  for (std::size_t s = 0; s < slots_.size(); ++s) {
    if (slots_[s].used && slots_[s].id == id) return static_cast<int>(s);
  }
  return -1;
}

int VelocityHistory::take(TimeNs stamp) {
  int oldest = -1;
  for (std::size_t s = 0; s < slots_.size(); ++s) {
    const Slot& sl = slots_[s];
    if (!sl.used || stamp - sl.last > forget_ns_) return static_cast<int>(s);
    if (oldest < 0 || sl.last < slots_[static_cast<std::size_t>(oldest)].last) oldest = static_cast<int>(s);
  }
  if (oldest >= 0) ++reused_;
  return oldest;
}

void VelocityHistory::record(TimeNs stamp, std::span<const PersonEstimate> people) {
  if (any_ && stamp <= last_stamp_) return;
  any_ = true;
  last_stamp_ = stamp;
  int stored = 0;
  for (const PersonEstimate& pe : people) {
    if (stored >= max_people_ || !pe.p_map.allFinite() || !pe.v_map.allFinite() ||
        !pe.cov.bottomRightCorner<2, 2>().allFinite()) {
      ++dropped_;
      continue;
    }
    int s = find(pe.id);
    if (s >= 0 && stamp - slots_[static_cast<std::size_t>(s)].last > forget_ns_) {
      slots_[static_cast<std::size_t>(s)].count = 0;  // gone too long: a new history
    }
    if (s < 0) {
      s = take(stamp);
      if (s < 0) {
        ++dropped_;
        continue;
      }
      slots_[static_cast<std::size_t>(s)] = Slot{true, pe.id, stamp, 0, 0};
    }
    Slot& sl = slots_[static_cast<std::size_t>(s)];
    Sample* ring = samples_.data() + static_cast<std::size_t>(s) * kRing;
    if (sl.count > 0) {
      if (sl.last == stamp) continue;  // the same id twice in one snapshot: the first counts
      const Sample& prev = ring[sl.head];
      const double reach = max_speed_ * to_seconds(stamp - prev.stamp) + 1.0;
      if (std::hypot(pe.p_map.x() - prev.px, pe.p_map.y() - prev.py) > reach) {
        ++jumps_;
        sl.count = 0;
      }
    }
    sl.head = sl.count == 0 ? 0 : (sl.head + 1) % kRing;
    sl.count = std::min(sl.count + 1, kRing);
    sl.last = stamp;
    const auto& P = pe.cov;
    ring[sl.head] = {stamp,   pe.p_map.x(), pe.p_map.y(), pe.v_map.x(), pe.v_map.y(),
                     P(2, 2), 0.5 * (P(2, 3) + P(3, 2)), P(3, 3)};
    ++stored;
  }
}

PastVelocity VelocityHistory::lookup(std::uint32_t id, TimeNs stamp) const {
  PastVelocity out;
  const int s = find(id);
  if (s < 0) return out;
  const Slot& sl = slots_[static_cast<std::size_t>(s)];
  const Sample* ring = samples_.data() + static_cast<std::size_t>(s) * kRing;
  double best = 0.0;
  for (int n = 0; n < sl.count; ++n) {
    const Sample& x = ring[(sl.head - n + kRing) % kRing];
    const double age = to_seconds(stamp - x.stamp);
    if (!(age >= 0.5 * lag_s_)) continue;
    const double off = std::abs(age - lag_s_);
    if (out.valid && off >= best) break;  // older samples only get farther from the lag
    out.valid = true;
    best = off;
    out.age_s = age;
    out.v = {x.vx, x.vy};
    out.cov << x.cxx, x.cxy, x.cxy, x.cyy;
  }
  return out;
}

}  // namespace carenav::planning
