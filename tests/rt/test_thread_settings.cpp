#include "carenav/rt/thread_settings.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <cstring>
#include <sstream>
#include <thread>

namespace carenav::rt {
namespace {

// Settings are applied on a fresh thread so the test runner's own thread keeps
// its scheduling and affinity.
template <class F>
auto on_new_thread(F f) {
  decltype(f()) result{};
  std::thread t([&] { result = f(); });
  t.join();
  return result;
}

TEST(ThreadSettings, ValidateNamesEachBrokenRule) {
  ThreadSettings s;
  s.name = "planner";
  s.priority = 60;
  s.cpus = {0, 1};
  Validator ok;
  s.validate(ok);
  EXPECT_TRUE(ok.ok());

  s.name = "a-very-long-thread-name";
  s.priority = 100;
  s.cpus = {1, -1, 1};
  Validator v;
  s.validate(v);
  ASSERT_EQ(v.issues().size(), 5u);
  EXPECT_EQ(v.issues()[0].key, "name");
  EXPECT_EQ(v.issues()[1].key, "priority");
  EXPECT_EQ(v.issues()[1].value, "100");
  EXPECT_EQ(v.issues()[2].key, "cpus[0]");
  EXPECT_EQ(v.issues()[2].rule, "must not be listed twice");
  EXPECT_EQ(v.issues()[3].key, "cpus[1]");
  EXPECT_EQ(v.issues()[3].rule, "must be a CPU number in 0..1023");
  EXPECT_EQ(v.issues()[4].key, "cpus[2]");
}

TEST(ThreadSettings, NameAndNormalSchedulingApply) {
  const auto [r, name, policy] = on_new_thread([] {
    const ApplyResult res = apply_thread_settings({"carenav-test-long-name", 0, {}});
    char buf[16] = {};
    pthread_getname_np(pthread_self(), buf, sizeof buf);
    return std::tuple{res, std::string(buf), sched_getscheduler(0)};
  });
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.message, "");
  EXPECT_EQ(name, "carenav-test-lo");  // cut to the 15-character limit
  EXPECT_EQ(policy, SCHED_OTHER);
}

TEST(ThreadSettings, AffinityToAnAllowedCpuApplies) {
  cpu_set_t allowed;
  ASSERT_EQ(sched_getaffinity(0, sizeof allowed, &allowed), 0);
  int cpu = 0;
  while (!CPU_ISSET(static_cast<std::size_t>(cpu), &allowed)) ++cpu;
  const auto [r, only] = on_new_thread([cpu] {
    const ApplyResult res = apply_thread_settings({"aff", 0, {cpu}});
    cpu_set_t now;
    sched_getaffinity(0, sizeof now, &now);
    return std::pair{res, CPU_COUNT(&now) == 1 && CPU_ISSET(static_cast<std::size_t>(cpu), &now)};
  });
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(only);
}

TEST(ThreadSettings, InvalidPriorityIsRefusedWithAClearReason) {
  const ApplyResult r = on_new_thread([] { return apply_thread_settings({"planner", 100, {}}); });
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.message, "real-time scheduling refused for thread 'planner' (SCHED_FIFO 100: " +
                           std::string(std::strerror(EINVAL)) + "); running with normal scheduling");
}

TEST(ThreadSettings, AbsentOrImpossibleCpuIsRefused) {
  const ApplyResult absent = on_new_thread([] { return apply_thread_settings({"laser", 0, {1000}}); });
  EXPECT_FALSE(absent.ok);
  EXPECT_EQ(absent.message, "CPU affinity refused for thread 'laser' (CPUs 1000: " +
                                std::string(std::strerror(EINVAL)) + "); running on any CPU");
  const ApplyResult impossible = on_new_thread([] { return apply_thread_settings({"laser", 0, {0, 5000}}); });
  EXPECT_FALSE(impossible.ok);
  EXPECT_EQ(impossible.message, "CPU affinity refused for thread 'laser' (CPUs 0,5000: outside 0..1023); running on any CPU");
}

TEST(ThreadSettings, SeveralRefusalsAreListedInOneMessage) {
  const ApplyResult r = on_new_thread([] { return apply_thread_settings({"can", -4, {1000}}); });
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("SCHED_FIFO -4"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("; CPU affinity refused for thread 'can'"), std::string::npos) << r.message;
}

TEST(ThreadSettings, RealTimePriorityIsAppliedOrRefusedNeverThrown) {
  // As root it may succeed; without privilege it must say EPERM.
  const auto [r, policy] = on_new_thread([] {
    const ApplyResult res = apply_thread_settings({"rt", 10, {}});
    return std::pair{res, sched_getscheduler(0)};
  });
  if (r.ok) {
    EXPECT_EQ(policy, SCHED_FIFO);
  } else {
    EXPECT_NE(r.message.find("SCHED_FIFO 10: " + std::string(std::strerror(EPERM))), std::string::npos) << r.message;
  }
}

TEST(ProcessSettings, NothingRequestedIsOk) {
  const ApplyResult r = apply_process_settings({});
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.message, "");
}

TEST(RtSettingsReporter, SaysTheFirstRefusalOnceAndCountsTheRest) {
  std::vector<std::string> lines;
  RtSettingsReporter reporter([&](std::string_view s) { lines.emplace_back(s); });
  reporter.report({true, ""});
  EXPECT_TRUE(lines.empty());
  const ApplyResult refused = on_new_thread([] { return apply_thread_settings({"planner", 100, {}}); });
  reporter.report(refused);
  reporter.report(refused);
  reporter.report({false, "memory locking refused (mlockall: x); running with pageable memory"});
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "carenav: real-time scheduling refused for thread 'planner' (SCHED_FIFO 100: " +
                          std::string(std::strerror(EINVAL)) + "); running with normal scheduling");
  EXPECT_EQ(reporter.refusals(), 3u);
  EXPECT_EQ(reporter.suppressed(), 2u);
  reporter.print_summary();
  reporter.print_summary();  // only once
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1], "carenav: 2 more real-time setting refusals not shown");
}

TEST(RtSettingsReporter, WritesToAStream) {
  std::ostringstream os;
  RtSettingsReporter reporter(os);
  reporter.report({false, "CPU affinity refused for thread 'x' (CPUs 9: y); running on any CPU"});
  reporter.print_summary();  // nothing held back: silent
  EXPECT_EQ(os.str(), "carenav: CPU affinity refused for thread 'x' (CPUs 9: y); running on any CPU\n");
}

}  // namespace
}  // namespace carenav::rt
