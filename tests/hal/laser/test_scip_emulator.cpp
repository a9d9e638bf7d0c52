// ScipClient against carenav-laser-emulator running as a separate process on
// loopback (port 0: the emulator prints the port it got). Waits are bounded by
// generous deadlines; assertions are on counters and data, not on timing.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/hal/laser/scip_client.hpp"
#include "carenav/hal/map/map_file.hpp"
#include "carenav/hal/sim/laser_model.hpp"
#include "child_process.hpp"

namespace carenav::hal::laser {
namespace {

namespace fs = std::filesystem;
using carenav::testing::ChildProcess;

/// carenav-laser-emulator on an ephemeral port, its stdout+stderr in a temporary
/// file; stopped with SIGTERM at the end (SIGKILL if it does not exit).
class Emulator {
 public:
  explicit Emulator(const std::vector<std::string>& args)
      : output_(output_file()), process_(CARENAV_LASER_EMULATOR, with_port(args), output_) {
    // "listening on port N" (up to 30 s: the simulator precomputes its map field).
    const std::string key = "listening on port ";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (process_.started() && std::chrono::steady_clock::now() < deadline) {
      const std::string text = process_.output();
      const auto at = text.find(key);
      if (at != std::string::npos && text.find('\n', at) != std::string::npos) {
        if (std::sscanf(text.c_str() + at, "listening on port %d", &port_) != 1) port_ = 0;
        break;
      }
      if (!process_.running()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  ~Emulator() {
    process_.signal(SIGTERM);
    process_.wait(30.0);
    std::error_code ec;
    fs::remove(output_, ec);  // a process still running keeps writing to the unlinked file until killed
  }
  Emulator(const Emulator&) = delete;
  Emulator& operator=(const Emulator&) = delete;
  int port() const { return port_; }

 private:
  static fs::path output_file() {
    static int count = 0;
    return fs::temp_directory_path() /
           ("carenav-laser-emu-" + std::to_string(::getpid()) + "-" + std::to_string(count++) + ".out");
  }
  static std::vector<std::string> with_port(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"--port", "0"};
    all.insert(all.end(), args.begin(), args.end());
    return all;
  }

  fs::path output_;
  ChildProcess process_;
  int port_ = 0;
};

struct Collect : ScanSink {
  std::vector<LaserScan> scans;
  void on_scan(const LaserScan& s) override { scans.push_back(s); }
};

/// Polls until `done` or 30 s.
bool run_until(ScipClient& c, Collect& sink, const std::function<bool()>& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    c.poll(20, sink);
    if (done()) return true;
  }
  return false;
}

ScipClientConfig client_for(int port) {
  ScipClientConfig cfg;
  cfg.port = port;
  cfg.backoff_initial_s = 0.05;
  cfg.backoff_max_s = 0.4;
  return cfg;
}

fs::path ward() { return fs::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml"; }

std::vector<std::string> sim_args() {
  return {"--map", ward().string(), "--pose", "1.5,10.0,0.3", "--noise-sigma", "0", "--dropout", "0"};
}

TEST(LaserEmulator, SimulatedScansMatchTheLaserModel) {
  Emulator emu(sim_args());
  ASSERT_GT(emu.port(), 0) << "emulator did not start";
  ScipClient client(client_for(emu.port()));
  Collect sink;
  ASSERT_TRUE(run_until(client, sink, [&] { return sink.scans.size() >= 3; }))
      << client.counters().last_error.data();
  EXPECT_STREQ(client.session().device_info().protocol.data(), "SCIP 2.0");

  // The same scan computed here: laser at the pose, no noise.
  const OccupancyGrid map = load_map_server(ward());
  sim::LaserModelConfig cfg;
  cfg.noise_sigma = 0.0;
  cfg.dropout_probability = 0.0;
  cfg.X_base_laser = Pose2{0.0, 0.0, 0.0};
  sim::LaserModel model(cfg, sim::PersonBodyConfig{}, map);
  LaserScan expected = model.make_scan_prototype();
  Rng rng(1);
  sim::ZigguratNormal normal;
  model.scan(Pose2{1.5, 10.0, 0.3}, {}, rng, normal, expected);

  const LaserScan& got = sink.scans.back();
  ASSERT_EQ(got.ranges.size(), expected.ranges.size());
  EXPECT_NEAR(got.angle_min, expected.angle_min, 1e-6);
  EXPECT_NEAR(got.angle_increment, expected.angle_increment, 1e-7);
  int finite = 0;
  for (std::size_t i = 0; i < got.ranges.size(); ++i) {
    const float e = expected.ranges[i], g = got.ranges[i];
    if (std::isfinite(e) && static_cast<double>(e) <= cfg.range_max) {
      ++finite;
      EXPECT_NEAR(static_cast<double>(g), static_cast<double>(e), 0.0006) << "beam " << i;
    } else if (std::isnan(e)) {
      EXPECT_TRUE(std::isnan(g)) << "beam " << i;
    } else {
      EXPECT_TRUE(std::isinf(g)) << "beam " << i;
    }
  }
  EXPECT_GT(finite, 500);
  EXPECT_EQ(client.counters().corrupt_replies, 0u);
}

/// The first `n` rows of a recorded-scan CSV, parsed here independently of the code under test.
std::vector<std::vector<float>> read_rows(const fs::path& p, std::size_t n) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::vector<float>> rows;
  bool header = false;
  while (rows.size() < n && std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    std::stringstream ss(line);
    std::string cell;
    std::vector<float> r;
    for (int col = 0; std::getline(ss, cell, ','); ++col)
      if (col >= 2) r.push_back(std::strtof(cell.c_str(), nullptr));
    rows.push_back(r);
  }
  return rows;
}

TEST(LaserEmulator, RecordedScansArriveAsRecorded) {
  const fs::path p = fs::path(CARENAV_SHARED_DATA_DIR) / "laser/demo_stationary_simple_environment/scans.csv";
  if (!fs::exists(p)) GTEST_SKIP() << "shared data missing: " << p;
  Emulator emu({"--scans", p.string()});
  ASSERT_GT(emu.port(), 0) << "emulator did not start";
  ScipClient client(client_for(emu.port()));
  Collect sink;
  ASSERT_TRUE(run_until(client, sink, [&] { return sink.scans.size() >= 12; }))
      << client.counters().last_error.data();
  const auto rows = read_rows(p, 12);
  ASSERT_EQ(rows.size(), 12u);
  for (std::size_t k = 0; k < 12; ++k) {
    const LaserScan& s = sink.scans[k];
    ASSERT_EQ(s.ranges.size(), 512u);
    EXPECT_NEAR(s.angle_min, -1.5707963705062866, 1e-6);
    EXPECT_NEAR(s.angle_increment, 0.006135923322290182, 1e-9);
    for (std::size_t i = 0; i < 512; ++i) {
      const float r = rows[k][i], g = s.ranges[i];
      const double mm = std::round(static_cast<double>(r) * 1000.0);
      if (std::isnan(r) || mm < 20.0) EXPECT_TRUE(std::isnan(g)) << k << " " << i;
      else if (std::isinf(r) || mm > 5600.0) EXPECT_TRUE(std::isinf(g)) << k << " " << i;
      else EXPECT_FLOAT_EQ(g, static_cast<float>(mm) * 0.001f) << k << " " << i;
    }
  }
  // Stamps are host time: increasing, about one scan period apart on average.
  const double mean_dt = to_seconds(sink.scans[11].stamp - sink.scans[1].stamp) / 10.0;
  EXPECT_GT(mean_dt, 0.05);
  EXPECT_LT(mean_dt, 0.2);
}

TEST(LaserEmulator, ReconnectsAfterTheConnectionDrops) {
  auto args = sim_args();
  args.insert(args.end(), {"--drop-connection-after", "4"});
  Emulator emu(args);
  ASSERT_GT(emu.port(), 0);
  ScipClient client(client_for(emu.port()));
  Collect sink;
  ASSERT_TRUE(run_until(client, sink, [&] { return client.counters().reconnects >= 2 && sink.scans.size() >= 10; }))
      << client.counters().last_error.data();
  EXPECT_GE(client.counters().disconnects, 2u);
  EXPECT_EQ(client.counters().corrupt_replies, 0u);
  for (std::size_t k = 1; k < sink.scans.size(); ++k) EXPECT_GT(sink.scans[k].seq, sink.scans[k - 1].seq);
}

TEST(LaserEmulator, BacksOffExponentiallyUpToTheCap) {
  // A port nobody listens on: every connect is refused.
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(s);
  ScipClientConfig cfg = client_for(ntohs(a.sin_port));
  cfg.backoff_initial_s = 0.01;
  cfg.backoff_max_s = 0.04;
  ScipClient client(cfg);
  Collect sink;
  std::vector<TimeNs> backoffs;
  ASSERT_TRUE(run_until(client, sink, [&] {
    if (backoffs.empty() || backoffs.back() != client.current_backoff()) backoffs.push_back(client.current_backoff());
    return client.counters().connect_failures >= 5;
  }));
  // 10 ms before the first failure, then 20, 40, and capped at 40.
  ASSERT_GE(backoffs.size(), 2u);
  EXPECT_EQ(backoffs[0], 20'000'000);
  EXPECT_EQ(backoffs[1], 40'000'000);
  EXPECT_EQ(client.current_backoff(), 40'000'000);
  EXPECT_EQ(client.counters().connects, 0u);
}

TEST(LaserEmulator, CountsCorruptedScans) {
  auto args = sim_args();
  args.insert(args.end(), {"--corrupt-every", "4"});
  Emulator emu(args);
  ASSERT_GT(emu.port(), 0);
  ScipClient client(client_for(emu.port()));
  Collect sink;
  ASSERT_TRUE(run_until(client, sink, [&] { return sink.scans.size() >= 15; }));
  const auto& c = client.counters();
  EXPECT_GE(c.checksum_errors, 4u);
  EXPECT_EQ(c.checksum_errors, c.corrupt_replies);
  // One in four sent is corrupted: errors ≈ (good + bad) / 4, within one in flight.
  const auto total = c.scans + c.checksum_errors;
  EXPECT_LE(c.checksum_errors, total / 4 + 1);
  EXPECT_GE(c.checksum_errors + 1, total / 4);
  EXPECT_TRUE(c.last_decode_error.is_checksum());
}

TEST(LaserEmulator, StallIsDetectedAndTheClientReconnects) {
  auto args = sim_args();
  args.insert(args.end(), {"--stall-after", "3"});
  Emulator emu(args);
  ASSERT_GT(emu.port(), 0);
  ScipClientConfig cfg = client_for(emu.port());
  cfg.stall_periods = 8;  // 8 × 25 ms
  ScipClient client(cfg);
  Collect sink;
  const auto& c = client.counters();
  ASSERT_TRUE(run_until(client, sink, [&] { return c.stalls >= 2 && c.reconnects >= 2 && sink.scans.size() >= 6; }))
      << c.last_error.data();
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(c.corrupt_replies, 0u);
}

}  // namespace
}  // namespace carenav::hal::laser
