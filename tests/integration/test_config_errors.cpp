// Every configuration error names the file, the key path (or line), the value and
// the rule, and is raised before anything starts.
#include <gtest/gtest.h>

#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"
#include "scenario_util.hpp"

namespace carenav {
namespace {

using testing::TempDir;

constexpr const char* kValid =
    "map: map.yaml\n"
    "start: {x: 1.5, y: 1.5}\n"
    "goals: [{x: 8.0, y: 1.5}]\n";

class ConfigErrors : public ::testing::Test {
 protected:
  ConfigErrors() : dir_("cfgerr") { hal::save_map_server(testing::walled_box(10.0, 3.0), dir_.path() / "map.yaml"); }

  /// Loads (and builds, so map and trajectory errors surface) a config; returns the error text.
  std::string error_of(const std::string& yaml) {
    const auto file = testing::write_text(dir_.path() / "c.yaml", yaml);
    try {
      rt::Controller c(rt::load_controller_config(file));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  TempDir dir_;
};

void expect_contains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "message: " << text << "\nexpected to contain: " << part;
}

TEST_F(ConfigErrors, ValidConfigLoads) { EXPECT_EQ(error_of(kValid), ""); }

TEST_F(ConfigErrors, UnknownTopLevelKey) {
  const auto m = error_of(std::string(kValid) + "sped: 3\n");
  expect_contains(m, "c.yaml:4: sped = sped: unknown key");
}

TEST_F(ConfigErrors, UnknownNestedKey) {
  const auto m = error_of(std::string(kValid) + "planner:\n  dwa:\n    nvv: 3\n");
  expect_contains(m, "planner.dwa.nvv");
  expect_contains(m, "unknown key");
}

TEST_F(ConfigErrors, WrongType) {
  const auto m = error_of(std::string(kValid) + "duration_s: soon\n");
  expect_contains(m, "c.yaml:4: duration_s = soon: must be a number");
}

TEST_F(ConfigErrors, WrongTypeForBool) {
  const auto m = error_of(std::string(kValid) + "patrol: maybe\n");
  expect_contains(m, "patrol = maybe: must be true or false");
}

TEST_F(ConfigErrors, ValueOutOfRange) {
  const auto m = error_of(std::string(kValid) + "laser:\n  beams: 0\n");
  expect_contains(m, "laser.beams = 0");
}

TEST_F(ConfigErrors, CrossFieldRuleNamesBothKeys) {
  const auto m = error_of(std::string(kValid) + "planner:\n  dwa:\n    v_max: 5.0\n");
  expect_contains(m, "planner.dwa.v_max = 5");
  expect_contains(m, "robot.max_wheel_speed");
}

TEST_F(ConfigErrors, MissingRequiredKey) {
  const auto m = error_of("start: {x: 1.5, y: 1.5}\ngoals: [{x: 8.0, y: 1.5}]\n");
  expect_contains(m, "map = (missing): is required");
}

TEST_F(ConfigErrors, YamlSyntaxErrorHasLine) {
  const auto m = error_of(std::string(kValid) + "robot: {footprint: [\n");
  expect_contains(m, "YAML syntax error");
}

TEST_F(ConfigErrors, MissingMapFile) {
  const auto m = error_of("map: nowhere.yaml\nstart: {x: 1.5, y: 1.5}\ngoals: [{x: 8.0, y: 1.5}]\n");
  expect_contains(m, "nowhere.yaml");
}

TEST_F(ConfigErrors, CorruptMapImage) {
  testing::write_text(dir_.path() / "bad.pgm", "P5\n10 10\n255\nshort");
  testing::write_text(dir_.path() / "bad.yaml",
                      "image: bad.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
                      "free_thresh: 0.196\n");
  const auto m = error_of("map: bad.yaml\nstart: {x: 0.2, y: 0.2}\ngoals: [{x: 0.3, y: 0.3}]\n");
  expect_contains(m, "bad.pgm");
}

TEST_F(ConfigErrors, BadTrajectoryRowNamesFileAndLine) {
  testing::write_text(dir_.path() / "walk.csv", "# a comment\nt_s,id,x_m,y_m\n0.0,1,2.0,1.0\n0.4,1,abc,1.0\n");
  const auto m = error_of(std::string(kValid) + "people:\n  replays:\n    - {file: walk.csv}\n");
  expect_contains(m, "walk.csv:4");
}

TEST_F(ConfigErrors, GoalOutsideMap) {
  const auto m = error_of("map: map.yaml\nstart: {x: 1.5, y: 1.5}\ngoals: [{x: 80.0, y: 1.5}]\n");
  expect_contains(m, "goals[0] = (80, 1.5): must lie inside map");
}

TEST_F(ConfigErrors, PatrolNeedsTwoGoals) {
  const auto m = error_of(std::string(kValid) + "patrol: true\n");
  expect_contains(m, "patrol = 1: needs at least two goals to travel between");
}

TEST_F(ConfigErrors, NoGoals) {
  const auto m = error_of("map: map.yaml\nstart: {x: 1.5, y: 1.5}\n");
  expect_contains(m, "goals = 0: must list at least one goal");
}

TEST_F(ConfigErrors, PerceptionKeysAreValidated) {
  const auto m = error_of(std::string(kValid) + "perception: {mode: magic, people_rate_hz: 0, sigma_xy: -0.1}\n");
  expect_contains(m, "perception.mode = magic: must be \"oracle\" or \"pipeline\"");
  expect_contains(m, "perception.people_rate_hz = 0: must be in (0, 100] Hz");
  expect_contains(m, "perception.sigma_xy = -0.1: must be in [0, 10] m");
  expect_contains(error_of(std::string(kValid) + "perception: {rate: 3}\n"), "perception.rate");
}

TEST_F(ConfigErrors, UnknownPlannerVariantListsTheKnownOnes) {
  const auto m = error_of(std::string(kValid) + "planner: {variant: pb}\n");
  expect_contains(m, "planner.variant = pb: must be one of: gdwa, gdwa-mo, pa, pa-beta");
}

TEST_F(ConfigErrors, CollisionProbabilityKeysAreValidated) {
  const auto m = error_of(std::string(kValid) +
                          "planner: {collision_probability: {policy: sometimes, reject_above: 0, beta: -1}}\n");
  expect_contains(m, "planner.collision_probability.policy = sometimes: must be trajectory or step");
  expect_contains(m, "planner.collision_probability.reject_above = 0: must be in (0, 1]");
  expect_contains(m, "planner.collision_probability.beta = -1: must be finite and >= 0 (1/s)");
  expect_contains(error_of(std::string(kValid) + "planner: {collision_probability: {polcy: step}}\n"),
                  "planner.collision_probability.polcy");
}

TEST_F(ConfigErrors, GdwaMoNeedsOraclePerceptionUntilTheTrackerLands) {
  const auto m = error_of(std::string(kValid) + "planner: {variant: gdwa-mo}\n");  // perception defaults to pipeline
  expect_contains(m, "planner.variant = gdwa-mo: needs people's velocities; the people tracker is not implemented "
                     "yet — use perception.mode: oracle (perception.mode is pipeline)");
  EXPECT_EQ(error_of(std::string(kValid) + "planner: {variant: gdwa-mo}\nperception: {mode: oracle}\n"), "");
}

TEST_F(ConfigErrors, MovingObstaclesKeysAreValidated) {
  const auto m = error_of(std::string(kValid) +
                          "perception: {mode: oracle}\nplanner: {variant: gdwa-mo, moving_obstacles: {margin: -1, horizon_s: 5}}\n");
  expect_contains(m, "planner.moving_obstacles.margin = -1: must be finite and >= 0 (m)");
  expect_contains(m, "planner.moving_obstacles.horizon_s = 5: must be <= dwa.horizon_s");
}

TEST_F(ConfigErrors, PeopleScenarioKeysLoad) {
  const auto file = testing::write_text(
      dir_.path() / "c.yaml",
      std::string(kValid) +
          "people:\n"
          "  walkers:\n"
          "    - {waypoints: [[2, 1], [8, 1]], offset: [0.5, -0.25], trigger_distance: 3.5}\n"
          "  crowd:\n"
          "    relaxation_time_s: 0.4\n"
          "    repulsion: {strength: 3.0, range: 0.25, step_s: 1.0}\n"
          "    wall_repulsion: {strength: 8, range: 0.1}\n"
          "    max_speed_factor: 1.5\n"
          "    sees_robot: true\n"
          "    agents:\n"
          "      - {start: [1, 1], goal: [9, 2], speed: 0.9, radius: 0.2, start_delay_s: 1.5, then: loop}\n"
          "      - {start: [9, 1], goal: [1, 2], then: return}\n");
  const rt::ControllerConfig c = rt::load_controller_config(file);
  ASSERT_EQ(c.world.walkers.size(), 1u);
  EXPECT_EQ(c.world.walkers[0].offset, Eigen::Vector2d(0.5, -0.25));
  EXPECT_DOUBLE_EQ(c.world.walkers[0].trigger_distance, 3.5);
  const hal::sim::CrowdConfig& k = c.world.crowd;
  ASSERT_EQ(k.agents.size(), 2u);
  EXPECT_EQ(k.agents[0].goal, Eigen::Vector2d(9.0, 2.0));
  EXPECT_DOUBLE_EQ(k.agents[0].speed, 0.9);
  EXPECT_DOUBLE_EQ(k.agents[0].radius, 0.2);
  EXPECT_DOUBLE_EQ(k.agents[0].start_delay_s, 1.5);
  EXPECT_EQ(k.agents[0].then, hal::sim::CrowdGoalAction::Loop);
  EXPECT_EQ(k.agents[1].then, hal::sim::CrowdGoalAction::Return);
  EXPECT_DOUBLE_EQ(k.agents[1].speed, 1.0);  // defaults
  EXPECT_DOUBLE_EQ(k.relaxation_time_s, 0.4);
  EXPECT_DOUBLE_EQ(k.repulsion_strength, 3.0);
  EXPECT_DOUBLE_EQ(k.repulsion_range, 0.25);
  EXPECT_DOUBLE_EQ(k.repulsion_step_s, 1.0);
  EXPECT_DOUBLE_EQ(k.wall_strength, 8.0);
  EXPECT_DOUBLE_EQ(k.wall_range, 0.1);
  EXPECT_DOUBLE_EQ(k.max_speed_factor, 1.5);
  EXPECT_TRUE(k.sees_robot);
  EXPECT_EQ(error_of(std::string(kValid) + "people:\n  crowd:\n    agents: [{start: [1, 1], goal: [9, 2]}]\n"), "");
}

TEST_F(ConfigErrors, PeopleScenarioKeyErrors) {
  const std::string people = std::string(kValid) + "people:\n";
  expect_contains(error_of(people + "  walkers: [{waypoints: [[2, 1]], offset: [1]}]\n"),
                  "people.walkers[0].offset = 1 values: must be [x, y]");
  expect_contains(error_of(people + "  walkers: [{waypoints: [[2, 1]], trigger_distance: -2}]\n"),
                  "people.walkers[0].trigger_distance = -2");
  expect_contains(error_of(people + "  crowd: {agents: [{start: [1, 1], goal: [2, 2], then: sideways}]}\n"),
                  "people.crowd.agents[0].then = sideways: must be stop, return or loop");
  expect_contains(error_of(people + "  crowd: {agents: [{goal: [2, 2]}]}\n"),
                  "people.crowd.agents[0].start = (missing): is required");
  expect_contains(error_of(people + "  crowd: {agents: [{start: [1, 1], goal: [2, 2], speed: 0}]}\n"),
                  "people.crowd.agents[0].speed = 0");
  expect_contains(error_of(people + "  crowd: {repulsion: {range: 0}}\n"), "people.crowd.repulsion.range = 0");
  expect_contains(error_of(people + "  crowd: {agents: [], sees: true}\n"), "people.crowd.sees");
  expect_contains(error_of(people + "  replays: [{file: x.csv, window_s: -1}]\n"), "window_s = -1");
  expect_contains(error_of(people + "  max_people: 1\n  crowd: {agents: [{start: [1, 1], goal: [2, 2]}, "
                           "{start: [3, 1], goal: [2, 2]}]}\n"),
                  "people.max_people = 1");
}

}  // namespace
}  // namespace carenav
