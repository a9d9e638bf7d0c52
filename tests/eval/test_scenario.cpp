// Scenario files: the overlay on the base configuration, the randomisers, ${data},
// and the errors for bad files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "scratch_dir.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/eval/scenario.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;

class ScenarioTest : public carenav::eval::test_support::ScratchDirTest {
 protected:
  ScenarioTest() : ScratchDirTest("carenav-eval-scenario") { fs::create_directories(dir_ / "sub"); }
  /// A scenario in sub/ over the project's sim.yaml.
  fs::path scenario(const std::string& body, const std::string& name = "sub/s.yaml") {
    return write(name, "scenario:\n  name: test_s\n  base: " + (fs::path(CARENAV_SOURCE_DIR) / "config/sim.yaml").string() +
                           "\n" + body);
  }
  std::string error_of(const fs::path& file, std::size_t episode = 0) {
    try {
      const Scenario s = load_scenario(file);
      EpisodeSpec e;
      e.episode = episode;
      e.data_dir = "/data/dir";
      (void)instantiate(s, e);
    } catch (const ConfigError& ex) {
      return ex.what();
    }
    return "";
  }
};

TEST_F(ScenarioTest, OverlayMergesMappingsAndReplacesSequences) {
  const auto f = scenario(
      "map: " + (fs::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml").string() + "\n" +
      "duration_s: 33\n"
      "robot: {footprint: {radius: 0.28}}\n"  // one key of a nested mapping
      "people:\n  walkers:\n    - {waypoints: [[5, 10], [6, 10]], speed: 0.5}\n");
  const Scenario s = load_scenario(f);
  const rt::ControllerConfig c = instantiate(s, {});
  EXPECT_EQ(c.duration_s, 33.0);
  EXPECT_EQ(c.world.robot.footprint.radius, 0.28);
  // Merged, not replaced: the base's other robot keys stay.
  EXPECT_EQ(c.world.robot.wheels.track_width, 0.40);
  EXPECT_EQ(c.world.robot.max_wheel_speed, 15.0);
  // Replaced, not merged: one walker instead of the base's seven.
  ASSERT_EQ(c.world.walkers.size(), 1u);
  EXPECT_EQ(c.world.walkers[0].speed, 0.5);
  // Untouched keys come from the base, its relative paths from the base's folder.
  EXPECT_EQ(c.goals.size(), 1u);
  EXPECT_EQ(c.goals[0].x, 36.0);
  // The base tree itself is unchanged by an episode (shared yaml-cpp nodes).
  EXPECT_EQ(s.base_tree["duration_s"].as<double>(), 120.0);
  EXPECT_EQ(s.base_tree["people"]["walkers"].size(), 7u);
}

TEST_F(ScenarioTest, RelativePathsFollowTheFileThatSetsThem) {
  // The base says maps/ward.yaml (relative to config/); without an overlay the map
  // still resolves there, and a relative map in the scenario resolves next to it.
  const Scenario plain = load_scenario(scenario("duration_s: 5\n"));
  EXPECT_EQ(fs::weakly_canonical(instantiate(plain, {}).map),
            fs::weakly_canonical(fs::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml"));
  fs::copy_file(fs::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml", dir_ / "sub/m.yaml");
  fs::copy_file(fs::path(CARENAV_SOURCE_DIR) / "config/maps/ward.pgm", dir_ / "sub/ward.pgm");
  const Scenario own = load_scenario(scenario("map: m.yaml\n"));
  EXPECT_EQ(fs::weakly_canonical(instantiate(own, {}).map), fs::weakly_canonical(dir_ / "sub/m.yaml"));
}

TEST_F(ScenarioTest, RandomisersDrawInRangeDeterministicallyPerEpisode) {
  const auto f = scenario(
      "duration_s: {uniform_int: [10, 12]}\n"
      "start: {x: {uniform: [2.0, 2.5]}, y: {normal: [10.0, 0.1]}, yaw_deg: {choice: [0, 90]}}\n");
  const Scenario s = load_scenario(f);
  std::set<double> xs, durations, yaws;
  for (std::size_t e = 0; e < 40; ++e) {
    EpisodeSpec spec;
    spec.episode = e;
    const rt::ControllerConfig a = instantiate(s, spec);
    const rt::ControllerConfig b = instantiate(s, spec);
    EXPECT_EQ(a.start.x, b.start.x);  // same episode → same draws, bit for bit
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_GE(a.start.x, 2.0);
    EXPECT_LT(a.start.x, 2.5);
    EXPECT_NEAR(a.start.y, 10.0, 0.6);
    EXPECT_TRUE(a.duration_s == 10.0 || a.duration_s == 11.0 || a.duration_s == 12.0) << a.duration_s;
    xs.insert(a.start.x);
    durations.insert(a.duration_s);
    yaws.insert(a.start.yaw);
  }
  EXPECT_EQ(xs.size(), 40u);        // every episode is a new one
  EXPECT_EQ(durations.size(), 3u);  // both ends of uniform_int are drawn
  EXPECT_EQ(yaws.size(), 2u);
  // Another suite seed gives other episodes; the seed key follows the episode.
  EpisodeSpec other;
  other.suite_seed = 2;
  EXPECT_NE(instantiate(s, other).start.x, instantiate(s, {}).start.x);
  EXPECT_NE(instantiate(s, other).seed, instantiate(s, {}).seed);
  // The planner does not enter the draws: the same episode with a planner given.
  EpisodeSpec with_planner;
  with_planner.planner = find_planner("gdwa");
  ASSERT_NE(with_planner.planner, nullptr);
  EXPECT_EQ(instantiate(s, with_planner).start.x, instantiate(s, {}).start.x);
}

TEST_F(ScenarioTest, DrawsFollowDocumentOrder) {
  // Two files whose first randomiser is the same draw the same first value.
  YAML::Node a = YAML::Load("{p: {uniform: [0, 1]}, q: {uniform: [0, 1]}}");
  YAML::Node b = YAML::Load("{p: {uniform: [0, 1]}}");
  Rng ra(5), rb(5);
  const YAML::Node da = draw_randomisers(a, ra, "", "a.yaml");
  const YAML::Node db = draw_randomisers(b, rb, "", "b.yaml");
  EXPECT_EQ(da["p"].as<double>(), db["p"].as<double>());
  EXPECT_NE(da["p"].as<double>(), da["q"].as<double>());
  // Values are written so that they read back exactly.
  Rng rc(5);
  EXPECT_EQ(da["p"].as<double>(), rc.uniform(0.0, 1.0));
  // The input tree is left as it was.
  EXPECT_TRUE(a["p"].IsMap());
}

TEST_F(ScenarioTest, DataVariableIsSubstitutedInStrings) {
  YAML::Node n = YAML::Load("{file: '${data}/pedestrians/eth.csv', list: ['a', '${data}x${data}']}");
  Rng r(1);
  const YAML::Node d = draw_randomisers(n, r, "/my/data", "f.yaml");
  EXPECT_EQ(d["file"].as<std::string>(), "/my/data/pedestrians/eth.csv");
  EXPECT_EQ(d["list"][1].as<std::string>(), "/my/datax/my/data");
  EXPECT_EQ(d["list"][0].as<std::string>(), "a");
}

TEST_F(ScenarioTest, MissingRequirementsAreReported) {
  const auto f = write("sub/r.yaml", "scenario:\n  name: r\n  base: " + (fs::path(CARENAV_SOURCE_DIR) / "config/sim.yaml").string() +
                                         "\n  requires: [here.txt, not_there.csv]\n");
  write("here.txt", "x");
  const Scenario s = load_scenario(f);
  const auto missing = missing_requirements(s, dir_);
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0], dir_ / "not_there.csv");
}

TEST_F(ScenarioTest, BadRandomiserNamesFileAndKey) {
  const auto f = scenario("people:\n  walkers:\n    - {waypoints: [[1, 2]], speed: {uniform: [1.0]}}\n");
  const std::string e = error_of(f);
  EXPECT_NE(e.find(f.string()), std::string::npos) << e;
  EXPECT_NE(e.find("people.walkers[0].speed.uniform"), std::string::npos) << e;
  EXPECT_NE(e.find("[lo, hi]"), std::string::npos) << e;
  EXPECT_NE(error_of(scenario("duration_s: {uniform: [5, 1]}\n")).find("lo <= hi"), std::string::npos);
  EXPECT_NE(error_of(scenario("duration_s: {uniform_int: [1.5, 3]}\n")).find("integers"), std::string::npos);
  EXPECT_NE(error_of(scenario("duration_s: {normal: [5, -1]}\n")).find("sigma >= 0"), std::string::npos);
  EXPECT_NE(error_of(scenario("duration_s: {choice: []}\n")).find("non-empty"), std::string::npos);
  EXPECT_NE(error_of(scenario("duration_s: {uniform: [1, x]}\n")).find("must be a number"), std::string::npos);
  EXPECT_NE(error_of(scenario("duration_s: {uniform: [1, 2], extra: 3}\n")).find("only key"), std::string::npos);
}

TEST_F(ScenarioTest, BadFilesAreClearErrors) {
  // YAML syntax error: file and line.
  const auto syntax = write("sub/bad.yaml", "scenario:\n  name: x\n  base: a\nmap: [1, 2\n");
  const std::string e1 = error_of(syntax);
  EXPECT_NE(e1.find(syntax.string() + ":"), std::string::npos) << e1;
  EXPECT_NE(e1.find("YAML syntax error"), std::string::npos) << e1;
  // Unknown key in the overlay: the config loader names it and the scenario file.
  const auto unknown = scenario("robot: {wheelz: 3}\n");
  const std::string e2 = error_of(unknown);
  EXPECT_NE(e2.find(unknown.string()), std::string::npos) << e2;
  EXPECT_NE(e2.find("robot.wheelz"), std::string::npos) << e2;
  EXPECT_NE(e2.find("unknown key"), std::string::npos) << e2;
  // A drawn value that breaks a rule of the configuration.
  const std::string e3 = error_of(scenario("duration_s: {uniform: [-5, -1]}\n"));
  EXPECT_NE(e3.find("duration_s"), std::string::npos) << e3;
  // Header problems.
  EXPECT_NE(error_of(write("sub/h1.yaml", "map: x\n")).find("scenario = "), std::string::npos);
  EXPECT_NE(error_of(write("sub/h2.yaml", "scenario: {name: Bad-Name, base: x}\n")).find("a-z, 0-9"), std::string::npos);
  EXPECT_NE(error_of(write("sub/h3.yaml", "scenario: {name: a, base: x, colour: red}\n")).find("scenario.colour"),
            std::string::npos);
  EXPECT_NE(error_of(write("sub/h4.yaml", "scenario: {name: a, base: nowhere.yaml}\n")).find("nowhere.yaml: file not found"),
            std::string::npos);
}

TEST_F(ScenarioTest, EpisodeSeedSeparatesScenariosEpisodesAndSuites) {
  EXPECT_EQ(episode_seed(1, "corridor", 3), episode_seed(1, "corridor", 3));
  EXPECT_NE(episode_seed(1, "corridor", 3), episode_seed(1, "corridor", 4));
  EXPECT_NE(episode_seed(1, "corridor", 3), episode_seed(1, "crossroad", 3));
  EXPECT_NE(episode_seed(1, "corridor", 3), episode_seed(2, "corridor", 3));
}

TEST_F(ScenarioTest, PlannerRegistry) {
  ASSERT_NE(find_planner("gdwa"), nullptr);
  EXPECT_FALSE(find_planner("gdwa")->needs_people);
  ASSERT_NE(find_planner("gdwa-mo"), nullptr);
  EXPECT_TRUE(find_planner("gdwa-mo")->needs_people);
  EXPECT_EQ(find_planner("nope"), nullptr);
  // A planner that needs people runs on the oracle unless told otherwise, and on
  // the people tracker's tracks with perception pipeline.
  const Scenario s = load_scenario(scenario("duration_s: 5\n"));
  EpisodeSpec e;
  e.planner = find_planner("gdwa-mo");
  EXPECT_TRUE(instantiate(s, e).perception.is_oracle());
  e.perception = "pipeline";
  const auto c = instantiate(s, e);
  EXPECT_FALSE(c.perception.is_oracle());
  EXPECT_TRUE(c.perception.provides_people());
  EXPECT_EQ(c.planner.variant, "gdwa-mo");
}

TEST_F(ScenarioTest, PlannerSpecsSetCollisionProbabilityOptions) {
  const Scenario s = load_scenario(scenario("duration_s: 5\n"));
  const PlannerSpec step = parse_planner("pa:policy=step:unexplored=off");
  EXPECT_EQ(step.name, "pa");
  EXPECT_TRUE(step.needs_people);
  EpisodeSpec e;
  e.planner = &step;
  const auto c = instantiate(s, e);
  EXPECT_EQ(c.planner.variant, "pa");
  EXPECT_EQ(c.planner.collision_probability.policy, "step");
  EXPECT_FALSE(c.planner.collision_probability.unexplored);
  const PlannerSpec beta = parse_planner("pa-beta:beta=1.59");
  e.planner = &beta;
  EXPECT_DOUBLE_EQ(instantiate(s, e).planner.collision_probability.beta, 1.59);
  EXPECT_EQ(parse_planner("gdwa").options.size(), 0u);
  EXPECT_THROW((void)parse_planner("pb"), ConfigError);
  EXPECT_THROW((void)parse_planner("pa:policy"), ConfigError);
  // Keys and values are the config loader's to check.
  const PlannerSpec bad = parse_planner("pa:polcy=step");
  e.planner = &bad;
  EXPECT_THROW((void)instantiate(s, e), ConfigError);
  // A dotted key is a path under planner; the base tree is not changed by it.
  const PlannerSpec reverse = parse_planner("pa:dwa.v_min=-0.2:policy=step");
  e.planner = &reverse;
  const auto r = instantiate(s, e);
  EXPECT_DOUBLE_EQ(r.planner.dwa.v_min, -0.2);
  EXPECT_EQ(r.planner.collision_probability.policy, "step");
  EXPECT_DOUBLE_EQ(r.planner.dwa.v_max, c.planner.dwa.v_max);
  e.planner = &step;
  EXPECT_DOUBLE_EQ(instantiate(s, e).planner.dwa.v_min, c.planner.dwa.v_min);
  const PlannerSpec positive = parse_planner("pa:dwa.v_min=0.1");  // the loader's rule: v_min <= 0
  e.planner = &positive;
  EXPECT_THROW((void)instantiate(s, e), ConfigError);
  for (const char* dotted : {"pa:.v_min=1", "pa:dwa.=1", "pa:dwa..v_min=1"})
    EXPECT_THROW((void)parse_planner(dotted), ConfigError) << dotted;
}

}  // namespace
}  // namespace carenav::eval
