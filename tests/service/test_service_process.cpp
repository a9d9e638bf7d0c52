// carenav as systemd runs it: the notify protocol on a socket we bind ourselves
// (READY=1, WATCHDOG=1, STATUS=, STOPPING=1) and clean stops on SIGTERM/SIGINT.
// Timeouts are generous (a loaded 2-core machine); nothing asserts a duration.
#include <gtest/gtest.h>

#include <algorithm>

#include "carenav_process.hpp"
#include "notify_socket.hpp"

namespace carenav {
namespace {

bool has(const std::vector<std::string>& lines, const std::string& line) {
  return std::find(lines.begin(), lines.end(), line) != lines.end();
}
bool has_prefix(const std::vector<std::string>& lines, const std::string& prefix) {
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.rfind(prefix, 0) == 0; });
}
std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + " | ";
  return s;
}

// --duration is only an upper bound here: a run that ends by itself is a
// timeout (exit 1); the test stops it with SIGTERM long before.
constexpr const char* kBound = "60";

TEST(ServiceProcess, NotifyProtocolReadyWatchdogStatusStopping) {
  testing::NotifySocket sock("svc-proto");
  const auto cfg = testing::write_test_config(sock.dir());
  testing::CarenavProcess p({"--config", cfg.string(), "--duration", kBound, "--realtime", "--quiet"},
                            {"NOTIFY_SOCKET=" + sock.path(), "WATCHDOG_USEC=2000000"}, sock.dir() / "out.txt",
                            /*with_watchdog_pid=*/true);
  ASSERT_TRUE(p.started());
  std::vector<std::string> seen;

  // STATUS= lines come from main before the run (loading, starting) and from the controller.
  EXPECT_TRUE(sock.wait_for("STATUS=", 30.0, seen, /*prefix=*/true)) << joined(seen);
  // READY=1 once the HAL is up and the first planner cycle has run (on_ready).
  EXPECT_TRUE(sock.wait_for("READY=1", 30.0, seen) || has(seen, "READY=1")) << joined(seen);
  // WATCHDOG=1 from on_healthy, about once a second.
  EXPECT_TRUE(sock.wait_for("WATCHDOG=1", 15.0, seen) || has(seen, "WATCHDOG=1")) << joined(seen);

  p.signal(SIGTERM);
  EXPECT_TRUE(sock.wait_for("STOPPING=1", 20.0, seen) || has(seen, "STOPPING=1")) << joined(seen);
  const int code = p.wait(30.0);
  EXPECT_EQ(code, 0) << p.output();
  EXPECT_NE(p.output().find("carenav: stopped"), std::string::npos) << p.output();
  // Order: READY before the first WATCHDOG, STOPPING last of the three.
  const auto at = [&](const std::string& l) { return std::find(seen.begin(), seen.end(), l) - seen.begin(); };
  if (has(seen, "READY=1") && has(seen, "WATCHDOG=1")) {
    EXPECT_LT(at("READY=1"), at("WATCHDOG=1")) << joined(seen);
  }
  if (has(seen, "WATCHDOG=1") && has(seen, "STOPPING=1")) {
    EXPECT_LT(at("WATCHDOG=1"), at("STOPPING=1")) << joined(seen);
  }
}

TEST(ServiceProcess, NoWatchdogPingsWhenTheWatchdogIsOff) {
  // NOTIFY_SOCKET without WATCHDOG_USEC (a unit without WatchdogSec=): READY and
  // STATUS as usual, never WATCHDOG=1.
  testing::NotifySocket sock("svc-nowd");
  const auto cfg = testing::write_test_config(sock.dir());
  testing::CarenavProcess p({"--config", cfg.string(), "--duration", kBound, "--realtime", "--quiet"},
                            {"NOTIFY_SOCKET=" + sock.path()}, sock.dir() / "out.txt");
  ASSERT_TRUE(p.started());
  std::vector<std::string> seen;
  ASSERT_TRUE(sock.wait_for("STATUS=starting", 30.0, seen, true)) << joined(seen);
  sock.wait_for("READY=1", 5.0, seen);
  sock.wait_for("WATCHDOG=1", 3.0, seen);  // would arrive within ~1 s if it were sent
  p.signal(SIGTERM);
  EXPECT_TRUE(sock.wait_for("STOPPING=1", 20.0, seen) || has(seen, "STOPPING=1")) << joined(seen);
  EXPECT_EQ(p.wait(30.0), 0) << p.output();
  EXPECT_FALSE(has(seen, "WATCHDOG=1")) << joined(seen);
}

TEST(ServiceProcess, ConfigurationErrorExitsTwoWithoutReady) {
  // Exit 2 is what RestartPreventExitStatus=2 keys on: never restarted in a loop.
  testing::NotifySocket sock("svc-cfgerr");
  const auto bad = sock.dir() / "bad.yaml";
  std::ofstream(bad) << "map: /nonexistent/map.yaml\nstart: {x: 1, y: 1}\ngoals: [{x: 2, y: 2}]\n";
  testing::CarenavProcess p({"--config", bad.string(), "--realtime", "--quiet"}, {"NOTIFY_SOCKET=" + sock.path()},
                            sock.dir() / "out.txt");
  ASSERT_TRUE(p.started());
  EXPECT_EQ(p.wait(30.0), 2) << p.output();
  std::vector<std::string> seen;
  sock.wait_for("READY=1", 0.5, seen);
  EXPECT_FALSE(has(seen, "READY=1")) << joined(seen);
  EXPECT_TRUE(has_prefix(seen, "STATUS=configuration error")) << joined(seen);
}

class StopSignal : public ::testing::TestWithParam<int> {};

TEST_P(StopSignal, StopsTheRealTimeRunCleanlyWithTheReport) {
  const int sig = GetParam();
  testing::NotifySocket sock(sig == SIGTERM ? "svc-term" : "svc-int");  // only for its temp dir
  const auto cfg = testing::write_test_config(sock.dir());
  testing::CarenavProcess p({"--config", cfg.string(), "--duration", kBound, "--realtime"}, {},
                            sock.dir() / "out.txt");
  ASSERT_TRUE(p.started());
  // The first status line ("t=... s pose=...") means the threads are running.
  ASSERT_TRUE(p.wait_for_output("status=", 30.0)) << p.output();
  p.signal(sig);
  const int code = p.wait(30.0);
  EXPECT_EQ(code, 0) << p.output();
  const std::string out = p.output();
  EXPECT_NE(out.find("carenav: stopped (real time"), std::string::npos) << out;
  EXPECT_NE(out.find("planner:"), std::string::npos) << out;  // the rest of the report
}

INSTANTIATE_TEST_SUITE_P(Signals, StopSignal, ::testing::Values(SIGTERM, SIGINT),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return std::string(param_info.param == SIGTERM ? "SIGTERM" : "SIGINT");
                         });

TEST(ServiceProcess, SecondSignalDuringShutdownDoesNotKill) {
  // sigaction without SA_RESETHAND: a second SIGTERM while the wheels ramp down
  // must not fall back to the default action (death by signal = "failed").
  testing::NotifySocket sock("svc-twice");
  const auto cfg = testing::write_test_config(sock.dir());
  testing::CarenavProcess p({"--config", cfg.string(), "--duration", kBound, "--realtime"}, {},
                            sock.dir() / "out.txt");
  ASSERT_TRUE(p.started());
  ASSERT_TRUE(p.wait_for_output("status=", 30.0)) << p.output();
  p.signal(SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the first handler run
  p.signal(SIGTERM);
  p.signal(SIGINT);
  EXPECT_EQ(p.wait(30.0), 0) << p.output();
  EXPECT_NE(p.output().find("carenav: stopped"), std::string::npos) << p.output();
}

}  // namespace
}  // namespace carenav
