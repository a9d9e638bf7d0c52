// ServiceNotifier against a bound notify socket: the datagrams sd_notify sends,
// the watchdog's rate limit, and the no-op and failure paths.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "carenav/rt/service_notifier.hpp"
#include "notify_socket.hpp"

namespace carenav {
namespace {

using rt::ServiceNotifier;

// The variables sd_notify and sd_watchdog_enabled read, set for one test.
class ServiceEnv {
 public:
  ServiceEnv(const std::string& socket, const std::string& watchdog_usec, const std::string& watchdog_pid) {
    set("NOTIFY_SOCKET", socket);
    set("WATCHDOG_USEC", watchdog_usec);
    set("WATCHDOG_PID", watchdog_pid);
  }
  ~ServiceEnv() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
  }

 private:
  static void set(const char* name, const std::string& value) {
    if (value.empty()) ::unsetenv(name);
    else ::setenv(name, value.c_str(), 1);
  }
};

std::string my_pid() { return std::to_string(::getpid()); }

TEST(ServiceNotifier, NoOpOutsideSystemd) {
  ServiceEnv env("", "", "");
  ServiceNotifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_FALSE(n.watchdog_enabled());
  n.ready("x");
  EXPECT_FALSE(n.watchdog(0));
  n.status("y");
  n.stopping();
  EXPECT_EQ(n.sent(), 0);
  EXPECT_EQ(n.failures(), 0);
}

TEST(ServiceNotifier, ReadyStatusStoppingReachTheSocket) {
  testing::NotifySocket sock("notifier");
  ServiceEnv env(sock.path(), "", "");
  ServiceNotifier n;
  ASSERT_TRUE(n.enabled());
  EXPECT_FALSE(n.watchdog_enabled());

  n.status("loading map");
  EXPECT_EQ(sock.receive(0), "STATUS=loading map");
  n.ready("running");
  EXPECT_EQ(sock.receive(0), "READY=1\nSTATUS=running");
  n.ready("again");  // once only
  EXPECT_EQ(sock.receive(0), "");
  n.status("two\nlines");  // one line: a newline would start a new KEY=VALUE
  EXPECT_EQ(sock.receive(0), "STATUS=two lines");
  n.stopping();
  EXPECT_EQ(sock.receive(0), "STOPPING=1");
  n.stopping("late");
  EXPECT_EQ(sock.receive(0), "");
  EXPECT_EQ(n.sent(), 4);
  EXPECT_EQ(n.failures(), 0);
}

TEST(ServiceNotifier, ReadyWithoutStatusIsBare) {
  testing::NotifySocket sock("notifier-bare");
  ServiceEnv env(sock.path(), "", "");
  ServiceNotifier n;
  n.ready();
  EXPECT_EQ(sock.receive(0), "READY=1");
}

TEST(ServiceNotifier, WatchdogPingsAtMostEveryHalfPeriod) {
  testing::NotifySocket sock("notifier-wd");
  ServiceEnv env(sock.path(), "2000000", my_pid());  // WatchdogSec=2s
  ServiceNotifier n;
  ASSERT_TRUE(n.watchdog_enabled());
  EXPECT_EQ(n.watchdog_period(), 2 * kNsPerSecond);

  const TimeNs t0 = 5 * kNsPerSecond;  // any monotonic origin
  EXPECT_TRUE(n.watchdog(t0));  // the first call always pings
  EXPECT_EQ(sock.receive(0), "WATCHDOG=1");
  EXPECT_FALSE(n.watchdog(t0 + 500 * kNsPerMillisecond));
  EXPECT_FALSE(n.watchdog(t0 + kNsPerSecond - 1));
  EXPECT_EQ(sock.receive(0), "");
  EXPECT_TRUE(n.watchdog(t0 + kNsPerSecond));  // exactly half the period
  EXPECT_EQ(sock.receive(0), "WATCHDOG=1");
  EXPECT_FALSE(n.watchdog(t0 + kNsPerSecond + 10));
  EXPECT_TRUE(n.watchdog(t0 + 5 * kNsPerSecond));  // a late call pings at once
  EXPECT_EQ(sock.receive(0), "WATCHDOG=1");
  EXPECT_EQ(n.sent(), 3);
}

TEST(ServiceNotifier, WatchdogOffWithoutWatchdogUsec) {
  testing::NotifySocket sock("notifier-nowd");
  ServiceEnv env(sock.path(), "", "");
  ServiceNotifier n;
  EXPECT_FALSE(n.watchdog(0));
  EXPECT_EQ(sock.receive(0), "");
}

TEST(ServiceNotifier, WatchdogForAnotherPidIsIgnored) {
  // WATCHDOG_PID names the process the manager watches; an inherited
  // environment in some other process must not ping for it.
  testing::NotifySocket sock("notifier-otherpid");
  ServiceEnv env(sock.path(), "2000000", std::to_string(::getpid() + 1));
  ServiceNotifier n;
  EXPECT_FALSE(n.watchdog_enabled());
  EXPECT_FALSE(n.watchdog(0));
  EXPECT_EQ(sock.receive(0), "");
}

TEST(ServiceNotifier, GarbageWatchdogUsecIsIgnored) {
  testing::NotifySocket sock("notifier-badusec");
  for (const char* bad : {"abc", "-5", "0", "12x"}) {
    ServiceEnv env(sock.path(), bad, my_pid());
    ServiceNotifier n;
    EXPECT_FALSE(n.watchdog_enabled()) << bad;
    EXPECT_FALSE(n.watchdog(0)) << bad;
  }
  EXPECT_EQ(sock.receive(0), "");
}

TEST(ServiceNotifier, UnreachableSocketCountsFailuresWithoutThrowing) {
  testing::NotifySocket sock("notifier-missing");
  ServiceEnv env((sock.dir() / "nobody-listens").string(), "", "");
  ServiceNotifier n;
  ASSERT_TRUE(n.enabled());
  n.ready();
  n.status("x");
  EXPECT_EQ(n.sent(), 0);
  EXPECT_EQ(n.failures(), 2);
  EXPECT_LT(n.last_error(), 0);
}

TEST(ServiceNotifier, RelativeSocketPathIsRejectedNotCrashing) {
  // sd_notify accepts only absolute paths, '@' (abstract) and vsock: addresses.
  ServiceEnv env("relative/notify", "", "");
  ServiceNotifier n;
  n.ready();
  EXPECT_EQ(n.sent(), 0);
  EXPECT_EQ(n.failures(), 1);
}

}  // namespace
}  // namespace carenav
