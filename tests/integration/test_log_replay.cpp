// The MCAP run log and --replay (issue 4): a --fast run with a log replays to
// the identical command stream; the log is byte-identical for the same
// configuration and seed; a changed configuration is reported as differences;
// truncated and corrupted logs report the byte offset and replay what precedes it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "carenav/hal/log/mcap_reader.hpp"
#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"
#include "carenav/rt/replay.hpp"
#include "carenav/rt/telemetry/log_codec.hpp"
#include "carenav/rt/telemetry/run_log.hpp"
#include "scenario_util.hpp"

namespace carenav {
namespace {

const std::string kSimYaml = std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml";

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}
void save(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << s;
}

rt::RunResult record(const std::filesystem::path& log, double duration_s = 6.0) {
  rt::ControllerConfig cfg = rt::load_controller_config(kSimYaml);
  cfg.duration_s = duration_s;
  rt::Controller controller(cfg);
  rt::RunOptions opts;
  opts.log_file = log;
  return controller.run(opts);
}

/// One recorded log shared by the tests of this file (a run takes a few seconds).
class LogReplay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("log-replay");
    log_ = dir_->path() / "run.mcap";
    result_ = new rt::RunResult(record(log_));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
  }
  static testing::TempDir* dir_;
  static std::filesystem::path log_;
  static rt::RunResult* result_;
};
testing::TempDir* LogReplay::dir_ = nullptr;
std::filesystem::path LogReplay::log_;
rt::RunResult* LogReplay::result_ = nullptr;

TEST_F(LogReplay, RunReportsItsLog) {
  const auto& l = result_->log;
  EXPECT_EQ(l.file, log_.string());
  EXPECT_TRUE(l.error.empty()) << l.error;
  EXPECT_EQ(l.telemetry_drops, 0u);
  EXPECT_EQ(l.bytes, std::filesystem::file_size(log_));
  std::uint64_t sum = 0;
  for (const auto& c : l.channels) {
    sum += c.message_count;
    if (c.topic == "/cmd_vel") {
      EXPECT_EQ(c.message_count, result_->planner_cycles);
    }
    if (c.topic == "/map" || c.topic == "/outcome") {
      EXPECT_EQ(c.message_count, 1u) << c.topic;
    }
    if (c.topic == "/scan" || c.topic == "/input/scan" || c.topic == "/tf" || c.topic == "/events") {
      EXPECT_GT(c.message_count, 0u) << c.topic;
    }
  }
  EXPECT_EQ(sum, l.messages);
  // Our own reader agrees: complete, CRCs verified, the counts and the configuration.
  hal::McapReader reader;
  const auto& rep = reader.read(log_, nullptr);
  EXPECT_TRUE(rep.ok()) << rep.describe(log_);
  EXPECT_TRUE(rep.data_crc_verified);
  EXPECT_EQ(rep.messages, l.messages);
  ASSERT_EQ(reader.metadata().size(), 1u);
  EXPECT_EQ(reader.metadata()[0].name, "carenav.config");
  EXPECT_EQ(reader.metadata()[0].values.at("yaml"), slurp(kSimYaml));
  EXPECT_EQ(reader.metadata()[0].values.at("seed"), "1");
}

TEST_F(LogReplay, ReplayReproducesTheCommandStream) {
  rt::ReplayOptions o;
  o.log = log_;
  const auto r = rt::replay_log(o);
  EXPECT_FALSE(r.damaged) << r.damage;
  EXPECT_TRUE(r.identical) << r.text(log_);
  EXPECT_EQ(r.recorded_commands, result_->planner_cycles);
  EXPECT_EQ(r.replayed_commands, r.recorded_commands);
  EXPECT_GT(r.scans, 100u);
  EXPECT_GT(r.wheel_states, 100u);
  EXPECT_GT(r.fixes, 10u);
  EXPECT_EQ(r.exit_code(), 0);
  EXPECT_NE(r.text(log_).find("commands, identical"), std::string::npos) << r.text(log_);
}

TEST_F(LogReplay, SameConfigAndSeedGiveAByteIdenticalLog) {
  const auto again = dir_->path() / "again.mcap";
  record(again);
  EXPECT_TRUE(slurp(again) == slurp(log_)) << "two --fast runs with the same config and seed wrote different logs";
}

TEST_F(LogReplay, ChangedConfigurationIsReportedNotFailed) {
  // The recorded configuration with a slower robot: the commands must differ.
  std::string yaml = slurp(kSimYaml);
  const auto at = yaml.find("v_max: 0.8");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 10, "v_max: 0.5");
  const auto map_at = yaml.find("map: maps/ward.yaml");
  ASSERT_NE(map_at, std::string::npos);
  yaml.replace(map_at, 19, "map: " + std::string(CARENAV_SOURCE_DIR) + "/config/maps/ward.yaml");
  const auto cfg = dir_->path() / "slower.yaml";
  save(cfg, yaml);
  rt::ReplayOptions o;
  o.log = log_;
  o.config = cfg;
  const auto r = rt::replay_log(o);
  EXPECT_TRUE(r.changed_config);
  EXPECT_FALSE(r.identical);
  EXPECT_GE(r.first_mismatch, 0);
  ASSERT_TRUE(r.recorded_at_mismatch && r.replayed_at_mismatch);
  EXPECT_NE(r.recorded_at_mismatch->v, r.replayed_at_mismatch->v);
  EXPECT_EQ(r.exit_code(), 0);
  EXPECT_NE(r.text(log_).find("first mismatch at command"), std::string::npos) << r.text(log_);
}

TEST_F(LogReplay, TruncatedLogReportsTheOffsetAndReplaysWhatPrecedesIt) {
  const std::string bytes = slurp(log_);
  const auto cut = dir_->path() / "truncated.mcap";
  save(cut, bytes.substr(0, bytes.size() * 6 / 10));
  rt::ReplayOptions o;
  o.log = cut;
  const auto r = rt::replay_log(o);
  EXPECT_TRUE(r.damaged);
  EXPECT_GT(r.damage_offset, 0u);
  EXPECT_LE(r.damage_offset, bytes.size() * 6 / 10);
  EXPECT_GT(r.recorded_commands, 5u);
  EXPECT_LT(r.recorded_commands, result_->planner_cycles);
  EXPECT_TRUE(r.identical) << r.text(cut);  // the part before the damage replays exactly
  EXPECT_EQ(r.exit_code(), 1);
  const std::string text = r.text(cut);
  EXPECT_NE(text.find("damaged at byte offset " + std::to_string(r.damage_offset)), std::string::npos) << text;
  EXPECT_NE(text.find("truncated"), std::string::npos) << text;
}

TEST_F(LogReplay, FlippedByteInAChunkReportsItsOffsetAndReplaysWhatPrecedesIt) {
  // The chunk holding the middle command: flip a byte of its compressed records.
  hal::McapReader reader;
  std::vector<std::uint64_t> chunk_offsets;
  reader.read(log_, [&](const hal::McapMessageView& m) {
    if (m.channel->topic == "/cmd_vel") chunk_offsets.push_back(m.record_offset);
  });
  ASSERT_GT(chunk_offsets.size(), 10u);
  const std::uint64_t chunk = chunk_offsets[chunk_offsets.size() / 2];
  ASSERT_NE(chunk, chunk_offsets.front()) << "the log has a single chunk: the test needs several";
  std::string bytes = slurp(log_);
  bytes[chunk + 200] = static_cast<char>(bytes[chunk + 200] ^ 0x5A);
  const auto bad = dir_->path() / "flipped.mcap";
  save(bad, bytes);
  rt::ReplayOptions o;
  o.log = bad;
  const auto r = rt::replay_log(o);
  EXPECT_TRUE(r.damaged);
  EXPECT_EQ(r.damage_offset, chunk) << r.damage;
  EXPECT_GT(r.recorded_commands, 0u);
  EXPECT_LT(r.recorded_commands, chunk_offsets.size());
  EXPECT_TRUE(r.identical) << r.text(bad);
  EXPECT_EQ(r.exit_code(), 1);
  EXPECT_NE(r.text(bad).find("damaged at byte offset " + std::to_string(chunk)), std::string::npos) << r.text(bad);
}

TEST(LogReplayErrors, MissingAndGarbageFiles) {
  testing::TempDir dir("log-replay-errors");
  rt::ReplayOptions o;
  o.log = dir.path() / "nope.mcap";
  EXPECT_THROW(rt::replay_log(o), std::runtime_error);
  save(dir.path() / "garbage.mcap", "this is not an mcap file at all");
  o.log = dir.path() / "garbage.mcap";
  // No configuration can be recovered from it: a clear configuration error.
  try {
    rt::replay_log(o);
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("holds no configuration"), std::string::npos) << e.what();
  }
}

// A writer that falls behind: the producers never block, the oldest records are
// dropped and counted, and the log says so in /events and in its summary.
TEST(RunLogQueues, AWriterThatFallsBehindDropsWithACounter) {
  testing::TempDir dir("log-drops");
  LaserScan scan;
  scan.ranges.assign(10, 1.0f);
  estimation::LocalCostmap costmap;
  costmap.geometry.width = costmap.geometry.height = 4;
  costmap.cost.assign(16, 0);
  GridGeometry nf;
  nf.width = nf.height = 4;
  rt::telemetry::TelemetryQueues q(scan, costmap, nf, 4);
  rt::telemetry::RunLog log(dir.path() / "drops.mcap", {}, q, {});
  rt::telemetry::PlannerRecord r;
  const std::size_t pushed = 3 * decltype(q.planner)::capacity();
  for (std::size_t i = 0; i < pushed; ++i) {
    r.stamp = static_cast<TimeNs>(i) * 100'000'000;
    r.cycle = i + 1;
    q.planner.push(r);  // nobody drains: must not block
  }
  log.drain(r.stamp);
  log.finish("timeout", r.stamp);
  const auto& s = log.summary();
  EXPECT_EQ(s.telemetry_drops, pushed - decltype(q.planner)::capacity());
  std::uint64_t cmds = 0;
  for (const auto& c : s.channels) {
    if (c.topic == "/cmd_vel") cmds = c.message_count;
  }
  EXPECT_EQ(cmds, decltype(q.planner)::capacity());  // the newest ones
  bool event = false;
  hal::McapReader reader;
  reader.read(dir.path() / "drops.mcap", [&](const hal::McapMessageView& m) {
    const std::string text(reinterpret_cast<const char*>(m.data.data()), m.data.size());
    if (m.channel->topic == "/events" && text.find("log telemetry drops: 128") != std::string::npos) event = true;
  });
  EXPECT_TRUE(reader.report().ok()) << reader.report().describe(dir.path() / "drops.mcap");
  EXPECT_TRUE(event) << "no drop event in /events";
}

TEST(LogCodec, InputsRoundTripBitExact) {
  using namespace rt::telemetry;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  WheelState w{123456789, 0.1 + 0.2, -inf, nan, 1e-310};
  TickInfo t{42, 987654321};
  TickInfo t2;
  WheelState w2;
  std::string err;
  ASSERT_TRUE(decode_wheel_state(encode_wheel_state(t, w), t2, w2, err)) << err;
  EXPECT_EQ(t2.tick, 42u);
  EXPECT_EQ(t2.tick_time, 987654321);
  EXPECT_EQ(w2.left_position, 0.1 + 0.2);
  EXPECT_EQ(w2.right_position, -inf);
  EXPECT_TRUE(std::isnan(w2.left_velocity));
  EXPECT_EQ(w2.right_velocity, 1e-310);

  LaserScan s;
  s.stamp = 5;
  s.seq = 7;
  s.angle_min = -2.35619449f;
  s.angle_increment = 0.00436332313f;
  s.range_min = 0.05f;
  s.range_max = 30.0f;
  s.ranges = {1.0f / 3.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), 0.0f, 29.999998f};
  LaserScan s2;
  ASSERT_TRUE(decode_scan_input(encode_scan_input(t, s), t2, s2, err)) << err;
  EXPECT_EQ(s2.angle_min, s.angle_min);
  EXPECT_EQ(s2.angle_increment, s.angle_increment);
  ASSERT_EQ(s2.ranges.size(), s.ranges.size());
  EXPECT_EQ(std::memcmp(s2.ranges.data(), s.ranges.data(), s.ranges.size() * sizeof(float)), 0);

  // Malformed messages are rejected with a reason, not a crash.
  EXPECT_FALSE(decode_scan_input("{\"tick\": 1}", t2, s2, err));
  EXPECT_FALSE(err.empty());
  EXPECT_FALSE(decode_wheel_state("not json", t2, w2, err));
  std::string bad = encode_scan_input(t, s);
  bad.replace(bad.find("\"count\":5"), 9, "\"count\":6");
  EXPECT_FALSE(decode_scan_input(bad, t2, s2, err));
  EXPECT_NE(err.find("bytes for 6 beams"), std::string::npos) << err;
}

}  // namespace
}  // namespace carenav

namespace carenav {
namespace {

// Oracle perception: the people observations the estimation stage consumed are
// recorded (/input/people) and replayed, so a planner that reads people
// (gdwa-mo) replays identically too.
TEST(LogReplayOracle, PeopleObservationsAreRecordedAndReplayed) {
  testing::TempDir dir("log-replay-oracle");
  std::string yaml = slurp(kSimYaml);
  const auto map_at = yaml.find("map: maps/ward.yaml");
  ASSERT_NE(map_at, std::string::npos);
  yaml.replace(map_at, std::string("map: maps/ward.yaml").size(),
               "map: " + (std::filesystem::path(kSimYaml).parent_path() / "maps/ward.yaml").string());
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"  variant: gdwa ", "  variant: gdwa-mo "},
                                  {"  mode: pipeline ", "  mode: oracle "}}) {
    const auto at = yaml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    yaml.replace(at, from.size(), to);
  }
  const auto cfg_file = dir.path() / "oracle.yaml";
  save(cfg_file, yaml);
  rt::ControllerConfig cfg = rt::load_controller_config(cfg_file);
  ASSERT_EQ(cfg.planner.variant, "gdwa-mo");
  cfg.duration_s = 8.0;
  const auto log = dir.path() / "oracle.mcap";
  rt::Controller controller(cfg);
  rt::RunOptions opts;
  opts.log_file = log;
  const auto run = controller.run(opts);
  ASSERT_GT(run.planner_cycles, 50u);
  rt::ReplayOptions o;
  o.log = log;
  const auto r = rt::replay_log(o);
  EXPECT_FALSE(r.damaged) << r.damage;
  EXPECT_GT(r.people, 50u);  // 10 Hz over 8 s
  EXPECT_TRUE(r.identical) << r.text(log);
  EXPECT_EQ(r.replayed_commands, r.recorded_commands);
}

}  // namespace
}  // namespace carenav

namespace carenav {
namespace {

// `pipeline` perception with gdwa-mo: the people tracker runs again in replay on
// the recorded scans and poses (with the same registered map), so the commands
// that depend on its tracks replay identically; its detections and clusters are
// logged once per tracked scan.
TEST(LogReplayPipeline, PeopleTrackerRunsIdenticallyInReplay) {
  testing::TempDir dir("log-replay-tracker");
  std::string yaml = slurp(kSimYaml);
  const auto map_at = yaml.find("map: maps/ward.yaml");
  ASSERT_NE(map_at, std::string::npos);
  yaml.replace(map_at, std::string("map: maps/ward.yaml").size(),
               "map: " + (std::filesystem::path(kSimYaml).parent_path() / "maps/ward.yaml").string());
  const auto at = yaml.find("  variant: gdwa ");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, std::string("  variant: gdwa ").size(), "  variant: gdwa-mo ");
  const auto cfg_file = dir.path() / "tracker.yaml";
  save(cfg_file, yaml);
  rt::ControllerConfig cfg = rt::load_controller_config(cfg_file);
  ASSERT_EQ(cfg.perception.mode, "pipeline");
  cfg.duration_s = 8.0;
  const auto log = dir.path() / "tracker.mcap";
  rt::Controller controller(cfg);
  rt::RunOptions opts;
  opts.log_file = log;
  const auto run = controller.run(opts);
  ASSERT_GT(run.planner_cycles, 50u);
  ASSERT_GT(run.people_tracker.max_tracks, 0u);
  std::uint64_t detections = 0, clusters = 0, estimates = 0;
  for (const auto& c : run.log.channels) {
    if (c.topic == "/people/detections") detections = c.message_count;
    if (c.topic == "/people/clusters") clusters = c.message_count;
    if (c.topic == "/people/estimate") estimates = c.message_count;
  }
  EXPECT_EQ(detections, run.people_tracker.stats.scans_accepted);
  EXPECT_EQ(clusters, run.people_tracker.stats.scans_accepted);
  EXPECT_EQ(estimates, run.planner_cycles);
  // A track on /people/estimate carries its ellipse and its label.
  hal::McapReader reader;
  bool labelled = false, cluster_ellipse = false;
  reader.read(log, [&](const hal::McapMessageView& m) {
    const std::string text(reinterpret_cast<const char*>(m.data.data()), m.data.size());
    if (m.channel->topic == "/people/estimate" && text.find("\"texts\":[{") != std::string::npos) labelled = true;
    if (m.channel->topic == "/people/clusters" && text.find("\"cylinders\":[{") != std::string::npos) {
      cluster_ellipse = true;
    }
  });
  EXPECT_TRUE(reader.report().ok()) << reader.report().describe(log);
  EXPECT_TRUE(labelled);
  EXPECT_TRUE(cluster_ellipse);
  rt::ReplayOptions o;
  o.log = log;
  const auto r = rt::replay_log(o);
  EXPECT_FALSE(r.damaged) << r.damage;
  EXPECT_TRUE(r.identical) << r.text(log);
  EXPECT_EQ(r.replayed_commands, r.recorded_commands);
}

}  // namespace
}  // namespace carenav
