#include "carenav/rt/periodic_loop.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace carenav::rt {
namespace {

constexpr TimeNs kPeriod = 100 * kNsPerMillisecond;
constexpr TimeNs kT0 = 10 * kNsPerSecond;

// Drives one cycle on a virtual clock: wake `wake_delay` after the deadline,
// work for `compute`. Returns end_cycle()'s safe-stop flag.
class VirtualLoop : public ::testing::Test {
 protected:
  VirtualClock clock{0};
  PeriodicLoop loop{clock, PeriodicLoopConfig{kPeriod, 3}};

  void SetUp() override { loop.start(kT0); }
  bool cycle(TimeNs compute, TimeNs wake_delay = 0) {
    clock.advance_to(loop.next_deadline() + wake_delay);
    last_deadline = loop.wait_next();
    clock.advance_to(clock.now() + compute);
    return loop.end_cycle();
  }
  TimeNs last_deadline = 0;
};

TEST_F(VirtualLoop, OnTimeCyclesAdvanceByExactlyOnePeriod) {
  for (int i = 0; i < 1000; ++i) {
    EXPECT_FALSE(cycle(kPeriod / 3, 1234));
    ASSERT_EQ(last_deadline, kT0 + i * kPeriod);
  }
  EXPECT_EQ(loop.next_deadline(), kT0 + 1000 * kPeriod);  // no drift
  const LoopStats s = loop.stats();
  EXPECT_EQ(s.cycles, 1000u);
  EXPECT_EQ(s.overruns, 0u);
  EXPECT_EQ(s.skipped_slots, 0u);
  EXPECT_EQ(loop.wakeup_latency().count(), 1000u);
  EXPECT_EQ(loop.wakeup_latency().max(), 1234);
  EXPECT_EQ(loop.compute_time().max(), kPeriod / 3);
}

TEST_F(VirtualLoop, EndingExactlyOnTheNextDeadlineIsNotAnOverrun) {
  EXPECT_FALSE(cycle(kPeriod));
  EXPECT_EQ(loop.stats().overruns, 0u);
  EXPECT_EQ(loop.next_deadline(), kT0 + kPeriod);
}

TEST_F(VirtualLoop, OverrunSkipsTheMissedSlots) {
  EXPECT_FALSE(cycle(kPeriod + kPeriod / 2));  // ends at +1.5 periods: slot +1 missed
  EXPECT_EQ(loop.next_deadline(), kT0 + 2 * kPeriod);
  EXPECT_EQ(loop.stats().overruns, 1u);
  EXPECT_EQ(loop.stats().skipped_slots, 1u);

  EXPECT_FALSE(cycle(kPeriod / 10));  // on time again
  EXPECT_EQ(last_deadline, kT0 + 2 * kPeriod);
  EXPECT_EQ(loop.next_deadline(), kT0 + 3 * kPeriod);

  EXPECT_FALSE(cycle(3 * kPeriod + 1));  // ends 1 ns past +3 periods: 3 slots missed
  EXPECT_EQ(loop.next_deadline(), kT0 + 7 * kPeriod);
  EXPECT_EQ(loop.stats().overruns, 2u);
  EXPECT_EQ(loop.stats().skipped_slots, 4u);

  EXPECT_FALSE(cycle(2 * kPeriod));  // ends exactly on +2: slot +1 missed, +2 due now
  EXPECT_EQ(loop.next_deadline(), kT0 + 9 * kPeriod);
  EXPECT_EQ(loop.stats().skipped_slots, 5u);
  EXPECT_EQ(loop.stats().cycles, 4u);
}

TEST_F(VirtualLoop, LateWakeUpCountsAsOverrun) {
  EXPECT_FALSE(cycle(kPeriod / 10, 2 * kPeriod + kPeriod / 2));  // woke 2.5 periods late
  EXPECT_EQ(loop.wakeup_latency().max(), 2 * kPeriod + kPeriod / 2);
  EXPECT_EQ(loop.compute_time().max(), kPeriod / 10);
  EXPECT_EQ(loop.stats().overruns, 1u);
  EXPECT_EQ(loop.stats().skipped_slots, 2u);
  EXPECT_EQ(loop.next_deadline(), kT0 + 3 * kPeriod);
}

TEST_F(VirtualLoop, ConsecutiveOverrunsLatchTheSafeStop) {
  EXPECT_FALSE(cycle(2 * kPeriod));
  EXPECT_FALSE(cycle(2 * kPeriod));
  EXPECT_EQ(loop.stats().consecutive_overruns, 2);
  EXPECT_FALSE(cycle(kPeriod / 2));  // an on-time cycle resets the run
  EXPECT_EQ(loop.stats().consecutive_overruns, 0);
  EXPECT_FALSE(cycle(2 * kPeriod));
  EXPECT_FALSE(cycle(2 * kPeriod));
  EXPECT_TRUE(cycle(2 * kPeriod));  // third in a row
  EXPECT_EQ(loop.stats().consecutive_overruns, 3);
  EXPECT_TRUE(loop.stats().safe_stop);
  EXPECT_TRUE(cycle(kPeriod / 2));  // stays latched after an on-time cycle
  EXPECT_EQ(loop.stats().consecutive_overruns, 0);
  EXPECT_TRUE(loop.stats().safe_stop);
  EXPECT_EQ(loop.stats().overruns, 5u);

  loop.start(clock.now() + kPeriod);  // restart clears everything
  EXPECT_FALSE(loop.stats().safe_stop);
  EXPECT_EQ(loop.stats().cycles, 0u);
  EXPECT_EQ(loop.wakeup_latency().count(), 0u);
  EXPECT_FALSE(cycle(kPeriod / 2));
}

TEST(PeriodicLoopConfig, ValidateNamesFieldAndRule) {
  PeriodicLoopConfig cfg;
  Validator ok;
  cfg.validate(ok);
  EXPECT_TRUE(ok.ok());

  cfg.period = 0;
  cfg.max_consecutive_overruns = 0;
  Validator v;
  cfg.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "period");
  EXPECT_EQ(v.issues()[0].value, "0");
  EXPECT_EQ(v.issues()[0].rule, "must be > 0 ns");
  EXPECT_EQ(v.issues()[1].key, "max_consecutive_overruns");

  VirtualClock clock;
  EXPECT_THROW(PeriodicLoop(clock, cfg), ConfigError);
}

TEST(PeriodicLoopMonotonic, DeadlinesAreExactMultiplesOfThePeriod) {
  constexpr TimeNs period = 5 * kNsPerMillisecond;
  MonotonicClock clock;
  PeriodicLoop loop(clock, PeriodicLoopConfig{period, 1000});
  const TimeNs first = (clock.now() / period + 1) * period;
  loop.start(first);
  std::vector<TimeNs> deadlines;
  for (int i = 0; i < 20; ++i) {
    deadlines.push_back(loop.wait_next());
    EXPECT_GE(loop.wake_time(), deadlines.back());
    (void)loop.end_cycle();
  }
  for (std::size_t i = 0; i < deadlines.size(); ++i) {
    EXPECT_EQ(deadlines[i] % period, 0) << i;
    if (i > 0) {
      EXPECT_GT(deadlines[i], deadlines[i - 1]);
    }
  }
  // Exact spacing, unless the shared machine made us overrun (then slots skip).
  const LoopStats s = loop.stats();
  EXPECT_EQ(deadlines.back() - first, static_cast<TimeNs>(19 + s.skipped_slots) * period);
  EXPECT_EQ(s.cycles, 20u);
  EXPECT_EQ(loop.wakeup_latency().count(), 20u);
  EXPECT_GE(loop.wakeup_latency().min(), 0);
}

}  // namespace
}  // namespace carenav::rt
