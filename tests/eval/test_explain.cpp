// `carenav-eval explain` through the program and the library: the same options give
// the same explanation; it re-runs the suite's episode (same outcome as summary.json);
// its config.yaml reproduces the log byte for byte; --first-failure finds the first
// episode that failed, or exits 3; bad input exits 2 with a message naming it.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "scratch_dir.hpp"
#include "carenav/eval/explain.hpp"
#include "carenav/eval/scenario.hpp"
#include "carenav/eval/suite.hpp"
#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(CARENAV_SOURCE_DIR) / "tests/eval/data";
const fs::path kSim = fs::path(CARENAV_SOURCE_DIR) / "config/sim.yaml";

using carenav::eval::test_support::slurp;

std::size_t count_frames(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".png" ? 1u : 0u;
  return n;
}

/// "**outcome: X** at T s" of explain.md → "X at T".
std::string outcome_line(const std::string& md) {
  std::smatch m;
  if (!std::regex_search(md, m, std::regex(R"(\*\*outcome: ([a-z_]+)\*\* at ([0-9.]+) s)"))) return "?";
  return m[1].str() + " at " + m[2].str();
}

class ExplainTest : public carenav::eval::test_support::ScratchDirTest {
 protected:
  ExplainTest() : ScratchDirTest("carenav-eval-explain") {}
  /// An empty corridor of the ward (no people), 3.5 m to the goal; `duration` as YAML.
  fs::path empty_corridor(const std::string& name, const std::string& duration) const {
    return write(name + ".yaml", "scenario: {name: " + name + ", base: " + kSim.string() +
                                     "}\nduration_s: " + duration +
                                     "\nstart: {x: 2.5, y: 10.0, yaw_deg: 0}\ngoals: [{x: 6.0, y: 10.0}]\n"
                                     "people: {walkers: []}\n");
  }
};

TEST_F(ExplainTest, SameOptionsGiveIdenticalExplanation) {
  const fs::path out = dir_ / "out";
  const std::string args = "explain --scenario " + (kData / "tiny_corridor.yaml").string() +
                           " --planner gdwa --episode 2 --episodes 3 --quiet --out " + out.string();
  std::string err;
  ASSERT_EQ(run(args, &err), 0) << err;
  const std::string md = slurp(out / "explain.md");
  const std::string yaml = slurp(out / "config.yaml");
  const std::string mcap = slurp(out / "episode.mcap");
  const std::size_t frames = count_frames(out / "frames");
  const std::string first = slurp(out / "frames" / "frame_0000.png");
  EXPECT_GT(frames, 5u);
  EXPECT_NE(md.find("log check (hal::McapReader): ok"), std::string::npos) << md;
  ASSERT_EQ(run(args, &err), 0) << err;
  EXPECT_EQ(slurp(out / "explain.md"), md);
  EXPECT_EQ(slurp(out / "config.yaml"), yaml);
  EXPECT_EQ(slurp(out / "episode.mcap"), mcap);
  EXPECT_EQ(count_frames(out / "frames"), frames);
  EXPECT_EQ(slurp(out / "frames" / "frame_0000.png"), first);
}

TEST_F(ExplainTest, ReRunsTheSuitesEpisode) {
  const fs::path scenario = kData / "tiny_crossing.yaml";
  std::string err;
  ASSERT_EQ(run("scenarios --suite " + scenario.string() + " --planners pa --episodes 2 --jobs 1 --quiet --out " +
                    (dir_ / "suite").string(),
                &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "suite" / "summary.json"));
  for (int e = 0; e < 2; ++e) {
    const fs::path out = dir_ / ("e" + std::to_string(e));
    ASSERT_EQ(run("explain --scenario " + scenario.string() + " --planner pa --episodes 2 --quiet --episode " +
                      std::to_string(e) + " --out " + out.string(),
                  &err),
              0)
        << err;
    const auto& ep = j["scenarios"][0]["planners"]["pa"]["episodes"][static_cast<std::size_t>(e)];
    char t[32];
    std::snprintf(t, sizeof t, "%.2f", ep["end_time_s"].get<double>());
    EXPECT_EQ(outcome_line(slurp(out / "explain.md")), ep["outcome"].get<std::string>() + " at " + t) << "episode " << e;
  }
}

TEST_F(ExplainTest, ConfigYamlReproducesTheLogByteForByte) {
  const fs::path out = dir_ / "out";
  std::string err;
  ASSERT_EQ(run("explain --scenario " + (kData / "tiny_corridor.yaml").string() +
                    " --planner gdwa --episode 1 --episodes 2 --quiet --out " + out.string(),
                &err),
            0)
      << err;
  // What `carenav --config out/config.yaml --fast --log ...` does.
  rt::Controller controller(rt::load_controller_config(fs::absolute(out / "config.yaml")));
  rt::RunOptions o;
  o.log_file = dir_ / "again.mcap";
  (void)controller.run(o);
  const std::string a = slurp(out / "episode.mcap"), b = slurp(dir_ / "again.mcap");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "episode.mcap " << a.size() << " bytes, the rerun's " << b.size();
  LogCheck check;
  const auto cycles = read_planner_cycles(out / "episode.mcap", check);
  EXPECT_TRUE(check.ok) << check.issues;
  EXPECT_EQ(check.config_yaml, slurp(out / "config.yaml"));
  ASSERT_FALSE(cycles.empty());
  std::size_t with_trajectory = 0;
  for (const auto& c : cycles) with_trajectory += c.best.empty() ? 0u : 1u;
  EXPECT_GT(with_trajectory, cycles.size() / 2);
  // A damaged log: what comes before the damage is read, the check says where it is.
  std::ofstream(dir_ / "cut.mcap", std::ios::binary) << a.substr(0, a.size() / 2);
  LogCheck cut;
  const auto some = read_planner_cycles(dir_ / "cut.mcap", cut);
  EXPECT_FALSE(cut.ok);
  EXPECT_NE(cut.issues.find("offset"), std::string::npos) << cut.issues;
  EXPECT_LT(some.size(), cycles.size());
}

TEST_F(ExplainTest, FirstFailureExplainsTheFirstEpisodeThatFailed) {
  // 20 s is plenty for 3.5 m of empty corridor, 1.5 s is not: a certain timeout.
  const fs::path scenario = empty_corridor("sometimes_short", "{choice: [20, 20, 1.5]}");
  const Scenario s = load_scenario(scenario);
  const PlannerSpec planner = parse_planner("gdwa");
  SuiteOptions suite;
  std::size_t expected = 99;
  for (std::size_t e = 0; e < 12 && expected == 99; ++e) {
    if (episode_tree(s, suite_episode_spec(suite, e, &planner))["duration_s"].as<double>() == 1.5) expected = e;
  }
  ASSERT_LT(expected, 12u) << "no short episode among the first 12 draws";
  const fs::path out = dir_ / "out";
  std::string err;
  ASSERT_EQ(run("explain --scenario " + scenario.string() + " --planner gdwa --first-failure --episodes 12 --out " +
                    out.string(),
                &err),
            0)
      << err;
  const std::string md = slurp(out / "explain.md");
  EXPECT_NE(md.find(", episode " + std::to_string(expected) + ", planner gdwa"), std::string::npos) << md;
  EXPECT_EQ(outcome_line(md), "timeout at 1.50");
  EXPECT_NE(md.find(" " + std::to_string(expected) + " timeout"), std::string::npos) << md;
  for (std::size_t e = 0; e < expected; ++e) {
    EXPECT_NE(md.find(" " + std::to_string(e) + " success"), std::string::npos) << md;
  }
  EXPECT_NE(md.find("Time ran out at 1.50 s"), std::string::npos) << md;
  EXPECT_GT(count_frames(out / "frames"), 10u);  // 1.5 s at 0.1 s
}

TEST_F(ExplainTest, FirstFailureReportsAnEpisodeTheControllerRejects) {
  // y = -50 is outside the map: that episode is an error in the suite, and here.
  const fs::path scenario = write("off_map.yaml", "scenario: {name: off_map, base: " + kSim.string() +
                                                      "}\nduration_s: 20\nstart: {x: 2.5, y: {choice: [10.0, -50.0]}, "
                                                      "yaw_deg: 0}\ngoals: [{x: 6.0, y: 10.0}]\npeople: {walkers: []}\n");
  const Scenario s = load_scenario(scenario);
  const PlannerSpec planner = parse_planner("gdwa");
  std::size_t expected = 99;
  for (std::size_t e = 0; e < 12 && expected == 99; ++e) {
    if (episode_tree(s, suite_episode_spec(SuiteOptions{}, e, &planner))["start"]["y"].as<double>() < 0) expected = e;
  }
  ASSERT_LT(expected, 12u);
  ASSERT_GT(expected, 0u) << "episode 0 must build (the suite's rule), pick another layout";
  const fs::path out = dir_ / "out";
  std::string err;
  ASSERT_EQ(run("explain --scenario " + scenario.string() + " --planner gdwa --first-failure --episodes 12 --quiet --out " +
                    out.string(),
                &err),
            0)
      << err;
  const std::string md = slurp(out / "explain.md");
  EXPECT_EQ(outcome_line(md), "error at 0.00");
  EXPECT_NE(md.find("must lie inside map"), std::string::npos) << md;
  EXPECT_FALSE(fs::exists(out / "episode.mcap"));
  EXPECT_EQ(count_frames(out / "frames"), 0u);
  EXPECT_TRUE(fs::exists(out / "config.yaml"));
}

TEST_F(ExplainTest, FirstFailureExitsThreeWhenEveryEpisodeSucceeds) {
  const fs::path scenario = empty_corridor("always_long", "20");
  const fs::path out = dir_ / "out";
  std::string err;
  EXPECT_EQ(run("explain --scenario " + scenario.string() + " --planner gdwa --first-failure --episodes 2 --quiet --out " +
                    out.string(),
                &err),
            3);
  EXPECT_NE(err.find("all 2 episodes (0..1)"), std::string::npos) << err;
  EXPECT_NE(err.find("succeeded"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out / "explain.md"));
}

TEST_F(ExplainTest, BadInputExitsTwoNamingIt) {
  const std::string scenario = (kData / "tiny_corridor.yaml").string();
  std::string err;
  EXPECT_EQ(run("explain --scenario " + (dir_ / "nope.yaml").string() + " --planner gdwa", &err), 2);
  EXPECT_NE(err.find("nope.yaml: no such file"), std::string::npos) << err;
  EXPECT_EQ(run("explain --scenario " + scenario + " --planner nope", &err), 2);
  EXPECT_NE(err.find("--planner nope: unknown planner (known: gdwa"), std::string::npos) << err;
  EXPECT_EQ(run("explain --scenario " + scenario + " --planner pa:bad_option", &err), 2);
  EXPECT_NE(err.find("must be key=value"), std::string::npos) << err;
  EXPECT_EQ(run("explain --scenario " + scenario + " --planner gdwa --episode 50", &err), 2);
  EXPECT_NE(err.find("--episode 50: out of range for a suite of 50 episodes (0..49"), std::string::npos) << err;
  EXPECT_EQ(run("explain --scenario " + scenario + " --planner gdwa --episode 3 --episodes 3", &err), 2);
  EXPECT_NE(err.find("out of range"), std::string::npos) << err;
  EXPECT_EQ(run("explain --scenario " + scenario + " --planner gdwa --episode -1", &err), 2);
  EXPECT_NE(err.find("--episode -1: must be a non-negative integer"), std::string::npos) << err;
  EXPECT_EQ(run("explain --scenario " + scenario + " --planner gdwa --episode 1 --first-failure", &err), 2);
  EXPECT_NE(err.find("exclude each other"), std::string::npos) << err;
  EXPECT_EQ(run("explain --scenario " + scenario, &err), 2);
  EXPECT_NE(err.find("--planner SPEC is required"), std::string::npos) << err;
  EXPECT_EQ(run("explain --scenario " + scenario + " --planner gdwa --perception psychic", &err), 2);
  EXPECT_NE(err.find("must be oracle or pipeline"), std::string::npos) << err;
  // A scenario whose base configuration key is wrong: the loader's message, before anything runs.
  const fs::path bad = write("bad.yaml", "scenario: {name: bad, base: " + kSim.string() + "}\nduration_s: -3\n");
  EXPECT_EQ(run("explain --scenario " + bad.string() + " --planner gdwa --out " + (dir_ / "out").string(), &err), 2);
  EXPECT_NE(err.find("duration_s"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST(ExplainFrames, EveryPeriodThenDenselyOverTheLastSeconds) {
  ExplainOptions o;  // 0.5 s, then 0.1 s over the last 3 s
  const auto t = frame_times(5.3, o);
  ASSERT_EQ(t.size(), 5u + 31u);  // 0, 0.5, …, 2.0; 2.3, 2.4, …, 5.3
  EXPECT_DOUBLE_EQ(t[4], 2.0);
  EXPECT_NEAR(t[5], 2.3, 1e-12);
  EXPECT_DOUBLE_EQ(t.back(), 5.3);
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_GT(t[i], t[i - 1]);
  const auto s = frame_times(1.0, o);  // shorter than the window
  ASSERT_EQ(s.size(), 11u);
  EXPECT_DOUBLE_EQ(s.front(), 0.0);
  EXPECT_DOUBLE_EQ(s.back(), 1.0);
}

}  // namespace
}  // namespace carenav::eval
