#pragma once
// Each person's recent velocity estimates, by id, for the β posterior
// (intention_posterior.hpp): the planner sees one snapshot per cycle, the
// posterior needs the same person's velocity about a second before.
//
// Fixed capacity, allocated at construction: 2 × max_people slots of a ring of
// kRing samples. A slot is freed when its person has not been seen for
// 2 × lag_s; when every slot is taken, the one seen longest ago is reused. A
// track whose position jumps farther than a person can walk since its last
// sample (a label reused by the tracker) starts again from empty.
#include <cstdint>
#include <span>
#include <vector>

#include "carenav/core/samples.hpp"
#include "carenav/core/time.hpp"
#include "carenav/planning/prediction/intention_posterior.hpp"

namespace carenav::planning {

class VelocityHistory {
 public:
  static constexpr int kRing = 32;  ///< samples kept per person (3.2 s at the 10 Hz people rate)

  /// `lag_s`: how old the looked-up estimate should be (> 0); up to `max_people`
  /// people per record(); `max_speed`: m/s, the fastest a person walks (jump test).
  /// Not real-time safe.
  VelocityHistory(double lag_s, int max_people, double max_speed);

  /// Stores every person's estimate at `stamp`. A stamp not newer than the last
  /// one recorded is ignored (the planner may ask twice per snapshot); people
  /// with a non-finite position or velocity are not stored. Real-time safe.
  void record(TimeNs stamp, std::span<const PersonEstimate> people);
  /// The stored estimate of `id` whose age at `stamp` is nearest lag_s, of those
  /// at least lag_s / 2 old; invalid if there is none. Real-time safe.
  PastVelocity lookup(std::uint32_t id, TimeNs stamp) const;

  double lag_s() const { return lag_s_; }
  std::uint64_t reused_slots() const { return reused_; }  ///< every slot was taken
  std::uint64_t jumps() const { return jumps_; }          ///< histories restarted after a jump
  std::uint64_t not_stored() const { return dropped_; }   ///< non-finite estimates, or past max_people

 private:
  struct Slot {
    bool used = false;
    std::uint32_t id = 0;
    TimeNs last = 0;  ///< stamp of the newest sample
    int head = 0;     ///< index of the newest sample
    int count = 0;
  };
  struct Sample {
    TimeNs stamp = 0;
    double px = 0, py = 0, vx = 0, vy = 0, cxx = 0, cxy = 0, cyy = 0;
  };
  int find(std::uint32_t id) const;
  int take(TimeNs stamp);

  double lag_s_;
  double max_speed_;
  int max_people_;
  TimeNs forget_ns_;
  TimeNs last_stamp_ = 0;
  bool any_ = false;
  std::vector<Slot> slots_;
  std::vector<Sample> samples_;  ///< [slot × kRing + i]
  std::uint64_t reused_ = 0, jumps_ = 0, dropped_ = 0;
};

}  // namespace carenav::planning
