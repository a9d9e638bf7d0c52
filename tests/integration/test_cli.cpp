// The carenav command line, parsed and as a process: exit codes and messages.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "carenav/rt/cli.hpp"
#include "scenario_util.hpp"

namespace carenav {
namespace {

TEST(Cli, ParsesAllOptions) {
  std::string err;
  const auto o = rt::parse_cli({"--config", "a.yaml", "--seed", "9", "--duration", "12.5", "--summary", "s.json",
                                "--realtime", "--quiet"},
                               err);
  ASSERT_TRUE(o) << err;
  EXPECT_EQ(o->config, "a.yaml");
  EXPECT_EQ(*o->seed, 9u);
  EXPECT_DOUBLE_EQ(*o->duration_s, 12.5);
  EXPECT_EQ(o->summary, "s.json");
  EXPECT_TRUE(o->realtime);
  EXPECT_TRUE(o->quiet);
}

TEST(Cli, ParsesLogAndReplay) {
  std::string err;
  auto o = rt::parse_cli({"--config", "a.yaml", "--log", "run.mcap"}, err);
  ASSERT_TRUE(o) << err;
  EXPECT_EQ(o->log, "run.mcap");
  o = rt::parse_cli({"--replay", "run.mcap"}, err);  // no --config needed: the log holds it
  ASSERT_TRUE(o) << err;
  EXPECT_EQ(o->replay, "run.mcap");
  EXPECT_TRUE(o->config.empty());
  EXPECT_FALSE(rt::parse_cli({"--replay", "run.mcap", "--log", "b.mcap"}, err));
  EXPECT_EQ(err, "--replay cannot be combined with --log or --realtime");
  EXPECT_FALSE(rt::parse_cli({"--config", "a.yaml", "--log"}, err));
  EXPECT_EQ(err, "--log needs a value");
}

TEST(Cli, LastPacingFlagWins) {
  std::string err;
  const auto o = rt::parse_cli({"--config", "a.yaml", "--realtime", "--fast"}, err);
  ASSERT_TRUE(o);
  EXPECT_FALSE(o->realtime);
}

TEST(Cli, RejectsBadValues) {
  std::string err;
  EXPECT_FALSE(rt::parse_cli({"--config", "a.yaml", "--seed", "-3"}, err));
  EXPECT_EQ(err, "--seed -3: must be a non-negative integer");
  EXPECT_FALSE(rt::parse_cli({"--config", "a.yaml", "--duration", "0"}, err));
  EXPECT_EQ(err, "--duration 0: must be a positive number of seconds");
  EXPECT_FALSE(rt::parse_cli({"--config"}, err));
  EXPECT_EQ(err, "--config needs a value");
  EXPECT_FALSE(rt::parse_cli({"--bogus"}, err));
  EXPECT_EQ(err, "unknown option --bogus");
  EXPECT_FALSE(rt::parse_cli({}, err));
  EXPECT_EQ(err, "--config FILE is required");
}

struct ProcessResult {
  int exit_code;
  std::string output;
};

ProcessResult run(const std::string& args) {
  const std::string cmd = std::string(CARENAV_BIN) + " " + args + " 2>&1";
  FILE* f = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), f) != nullptr) out += buf.data();
  const int status = pclose(f);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(CliProcess, HelpAndVersionExitZero) {
  EXPECT_EQ(run("--help").exit_code, 0);
  const auto v = run("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.output.find("carenav "), std::string::npos);
}

TEST(CliProcess, UsageErrorExitsTwo) {
  const auto r = run("--frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown option --frobnicate"), std::string::npos) << r.output;
}

TEST(CliProcess, ConfigurationErrorExitsTwoBeforeStarting) {
  testing::TempDir dir("cli");
  const auto cfg = testing::write_text(dir.path() / "bad.yaml", "map: none.yaml\nstart: {x: 1, y: 1}\ngoals: [{x: 2, y: 2}]\nrobot: {wheelz: 1}\n");
  const auto r = run("--config " + cfg.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("robot.wheelz"), std::string::npos) << r.output;
  // Nothing ran: no status line, no report.
  EXPECT_EQ(r.output.find("planner:"), std::string::npos) << r.output;
}

TEST(CliProcess, RealDevicesInFastModeAreAConfigurationError) {
  testing::TempDir dir("clidev");
  hal::save_map_server(testing::walled_box(10.0, 3.0), dir.path() / "map.yaml");
  const std::string base = "map: map.yaml\nstart: {x: 1, y: 1.5}\ngoals: [{x: 8, y: 1.5}]\n";
  const auto laser = testing::write_text(dir.path() / "laser.yaml",
                                         base + "sensors: {laser: {source: scip, scip: {port: 1}}}\n");
  auto r = run("--config " + laser.string() + " --fast");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("sensors.laser.source = scip: a real laser runs in real time; start with --realtime"),
            std::string::npos)
      << r.output;
  const auto bus = testing::write_text(dir.path() / "bus.yaml", base + "drives: {bus: \"virtual:/nonexistent.sock\"}\n");
  r = run("--config " + bus.string() + " --fast");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("drives.bus = virtual:/nonexistent.sock"), std::string::npos) << r.output;
}

TEST(CliProcess, ShortFastRunWritesSummaryAndPicture) {
  testing::TempDir dir("clirun");
  const auto json = dir.path() / "out" / "summary.json";
  const auto r = run("--config " + std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml --fast --quiet --duration 5 --summary " +
                     json.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;  // 5 s is too short to reach the goal: a timeout
  EXPECT_NE(r.output.find("carenav: timeout"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(json));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "summary.png"));
  // The base configuration runs the laser people tracker: its leg detector's
  // counts are in the summary, the classifier's among them.
  std::ifstream is(json);
  const auto j = nlohmann::json::parse(is, nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  ASSERT_TRUE(j.contains("people_tracker")) << j.dump();
  const auto& legs = j.at("people_tracker").at("legs");
  EXPECT_GT(legs.at("detections").get<std::uint64_t>(), 0u) << legs.dump();
  EXPECT_EQ(legs.at("detections").get<std::uint64_t>(),
            legs.at("legs_apart").get<std::uint64_t>() + legs.at("one_leg_hidden").get<std::uint64_t>() +
                legs.at("legs_together").get<std::uint64_t>() + legs.at("single_legs").get<std::uint64_t>() +
                legs.at("classifier").at("legs").get<std::uint64_t>())
      << legs.dump();
  EXPECT_LE(legs.at("classifier").at("legs").get<std::uint64_t>(), legs.at("classifier").at("segments").get<std::uint64_t>());
}

}  // namespace
}  // namespace carenav
