// Every configuration error names the file, the key path (or line), the value and
// the rule, and is raised before anything starts.
#include <gtest/gtest.h>

#include <numbers>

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

TEST_F(ConfigErrors, DuplicateKeyIsRejected) {
  // yaml-cpp would keep both and return the first: the second section must not be lost silently.
  const auto m = error_of(std::string(kValid) + "perception:\n  mode: oracle\nperception:\n  mode: pipeline\n");
  expect_contains(m, "c.yaml:6: perception = perception: duplicate key (first at line 4)");
  const auto nested = error_of(std::string(kValid) + "planner:\n  dwa:\n    nv: 9\n    nv: 11\n");
  expect_contains(nested, "planner.dwa.nv = nv: duplicate key (first at line 6)");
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
                          "planner: {collision_probability: {policy: sometimes, reject_above: 0, beta: -1, "
                          "fallback_rule: bravest}}\n");
  expect_contains(m, "planner.collision_probability.policy = sometimes: must be trajectory or step");
  expect_contains(m, "planner.collision_probability.fallback_rule = bravest: must be least_risk or latest_contact");
  expect_contains(m, "planner.collision_probability.reject_above = 0: must be in (0, 1]");
  expect_contains(m, "planner.collision_probability.beta = -1: must be finite and >= 0 (1/s)");
  expect_contains(error_of(std::string(kValid) + "planner: {collision_probability: {polcy: step}}\n"),
                  "planner.collision_probability.polcy");
  // The people model's keys sit at the same level in the file (the prior's as beta_*).
  const auto p = error_of(std::string(kValid) +
                          "planner: {collision_probability: {q: -1, q_standing: -0.1, walking_speed: 0.01, "
                          "beta_prior_scale: 0, beta_samples: 0, min_sigma_xy: -1, history_s: 3}}\n");
  expect_contains(p, "planner.collision_probability.q = -1: must be ≥ 0 (m²/s³)");
  expect_contains(p, "planner.collision_probability.q_standing = -0.1: must be ≥ 0 (m²/s³)");
  expect_contains(p, "planner.collision_probability.walking_speed = 0.01: must be > standing_speed (m/s)");
  expect_contains(p, "planner.collision_probability.beta_prior_scale = 0");
  expect_contains(p, "planner.collision_probability.beta_samples = 0");
  expect_contains(p, "planner.collision_probability.min_sigma_xy = -1");
  expect_contains(p, "planner.collision_probability.history_s = 3: must be in [0, 2] (s; 0: no history)");
  EXPECT_EQ(p.find(".people."), std::string::npos) << p;
}

TEST_F(ConfigErrors, GdwaMoLoadsWithEitherPerception) {
  // pipeline (the default) gives the people tracker's tracks, oracle the simulator's people.
  EXPECT_EQ(error_of(std::string(kValid) + "planner: {variant: gdwa-mo}\n"), "");
  EXPECT_EQ(error_of(std::string(kValid) + "planner: {variant: gdwa-mo}\nperception: {mode: oracle}\n"), "");
  const rt::ControllerConfig c = rt::load_controller_config(
      testing::write_text(dir_.path() / "c.yaml", std::string(kValid) + "planner: {variant: gdwa-mo}\n"));
  EXPECT_TRUE(c.estimation.track_people);
  EXPECT_EQ(c.estimation.people_tracker.beams, c.world.laser.beams) << "the beam count comes from laser";
  const rt::ControllerConfig o = rt::load_controller_config(
      testing::write_text(dir_.path() / "o.yaml", std::string(kValid) + "perception: {mode: oracle}\n"));
  EXPECT_FALSE(o.estimation.track_people) << "oracle perception: no tracker";
}

TEST_F(ConfigErrors, PeopleTrackerKeysLoad) {
  // Every key of estimation.people_tracker, each away from its default.
  const auto file = testing::write_text(
      dir_.path() / "c.yaml",
      std::string(kValid) +
          "laser: {beams: 541, mount: {x: 0.1, y: 0.05, yaw_deg: 90}}\n"
          "estimation:\n"
          "  people_tracker:\n"
          "    mode: phd_legs\n"
          "    detection_range: 8.5\n"
          "    p_detect_occluded: 0.2\n"
          "    occlusion_margin: 0.3\n"
          "    use_online_static_grid: false\n"
          "    person_radius: 0.3\n"
          "    legs: {jump_distance: 0.11, jump_ratio: 0.03, max_invalid_gap: 2, min_points: 3, max_range: 9.0,\n"
          "           leg_width_min: 0.05, leg_width_max: 0.21, hidden_leg_width_min: 0.03, legs_gap_max: 0.45,\n"
          "           legs_apart_span_max: 0.75, max_background_segments: 3, together_width_min: 0.22,\n"
          "           together_width_max: 0.44, hidden_step_max: 0.35, hidden_span_max: 0.55, centre_offset: 0.05,\n"
          "           sigma_along: 0.07, sigma_across: 0.09, max_detections: 100}\n"
          "    clusters: {static_margin: 0.2, tolerance: 0.25, min_points: 4, max_points: 300, min_width: 0.06,\n"
          "               max_width: 0.9, max_range: 12.0, centre_offset: 0.07, sigma: 0.11, max_clusters: 200}\n"
          "    static_grid: {size: 16.0, resolution: 0.08, log_odds_hit: 0.4, log_odds_miss: 0.2, log_odds_max: 5.0,\n"
          "                  log_odds_min: -1.5, decay_rate: 0.4, static_threshold: 3.5, neighbourhood: 2,\n"
          "                  raytrace_range: 7.0, raytrace_beam_stride: 2}\n"
          "    phd: {process_noise: 1.5, p_survival: 0.98, p_detect: 0.85, clutter_intensity: 0.03, birth_weight: 0.12,\n"
          "          birth_velocity_sigma: 0.9, birth_gate: 9.0, update_gate: 13.0, gate_distance: 1.8,\n"
          "          prune_threshold: 2.0e-4, merge_threshold: 3.5, extract_threshold: 0.55, keep_threshold: 0.1,\n"
          "          min_variance: 2.0e-6, max_components: 200, max_measurements: 150, max_births: 50,\n"
          "          max_pairs_per_component: 5, stop_rate: 0.3, start_rate: 0.7, standing_process_noise: 0.02,\n"
          "          standing_decay_time: 0.4}\n"
          "    nn: {process_noise: 0.8, gate: 8.0, birth_velocity_sigma: 1.1, min_hits: 2, max_misses: 4,\n"
          "         max_tracks: 100, max_detections: 90, min_variance: 3.0e-6}\n");
  const rt::ControllerConfig c = rt::load_controller_config(file);
  const auto& e = c.estimation;
  const auto t = e.tracker_config();
  EXPECT_EQ(t.mode, estimation::people::TrackerMode::kPhdLegs);
  EXPECT_EQ(t.beams, 541) << "from laser.beams";
  EXPECT_DOUBLE_EQ(t.laser_x, 0.1) << "from laser.mount";
  EXPECT_DOUBLE_EQ(t.laser_y, 0.05);
  EXPECT_NEAR(t.laser_yaw, std::numbers::pi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(t.detection_range, 8.5);
  EXPECT_DOUBLE_EQ(t.p_detect_occluded, 0.2);
  EXPECT_DOUBLE_EQ(t.occlusion_margin, 0.3);
  EXPECT_FALSE(t.use_online_static_grid);
  EXPECT_DOUBLE_EQ(t.person_radius, 0.3);
  const auto& l = t.legs;
  EXPECT_DOUBLE_EQ(l.jump_distance, 0.11);
  EXPECT_DOUBLE_EQ(l.jump_ratio, 0.03);
  EXPECT_EQ(l.max_invalid_gap, 2);
  EXPECT_EQ(l.min_points, 3);
  EXPECT_DOUBLE_EQ(l.max_range, 9.0);
  EXPECT_DOUBLE_EQ(l.leg_width_min, 0.05);
  EXPECT_DOUBLE_EQ(l.leg_width_max, 0.21);
  EXPECT_DOUBLE_EQ(l.hidden_leg_width_min, 0.03);
  EXPECT_DOUBLE_EQ(l.legs_gap_max, 0.45);
  EXPECT_DOUBLE_EQ(l.legs_apart_span_max, 0.75);
  EXPECT_EQ(l.max_background_segments, 3);
  EXPECT_DOUBLE_EQ(l.together_width_min, 0.22);
  EXPECT_DOUBLE_EQ(l.together_width_max, 0.44);
  EXPECT_DOUBLE_EQ(l.hidden_step_max, 0.35);
  EXPECT_DOUBLE_EQ(l.hidden_span_max, 0.55);
  EXPECT_DOUBLE_EQ(l.centre_offset, 0.05);
  EXPECT_DOUBLE_EQ(l.sigma_along, 0.07);
  EXPECT_DOUBLE_EQ(l.sigma_across, 0.09);
  EXPECT_EQ(l.max_detections, 100);
  const auto& k = t.clusters;
  EXPECT_DOUBLE_EQ(k.static_margin, 0.2);
  EXPECT_DOUBLE_EQ(k.tolerance, 0.25);
  EXPECT_EQ(k.min_points, 4);
  EXPECT_EQ(k.max_points, 300);
  EXPECT_DOUBLE_EQ(k.min_width, 0.06);
  EXPECT_DOUBLE_EQ(k.max_width, 0.9);
  EXPECT_DOUBLE_EQ(k.max_range, 12.0);
  EXPECT_DOUBLE_EQ(k.centre_offset, 0.07);
  EXPECT_DOUBLE_EQ(k.sigma, 0.11);
  EXPECT_EQ(k.max_clusters, 200);
  const auto& g = t.static_grid;
  EXPECT_DOUBLE_EQ(g.size, 16.0);
  EXPECT_DOUBLE_EQ(g.resolution, 0.08);
  EXPECT_DOUBLE_EQ(g.log_odds_hit, 0.4);
  EXPECT_DOUBLE_EQ(g.log_odds_miss, 0.2);
  EXPECT_DOUBLE_EQ(g.log_odds_max, 5.0);
  EXPECT_DOUBLE_EQ(g.log_odds_min, -1.5);
  EXPECT_DOUBLE_EQ(g.decay_rate, 0.4);
  EXPECT_DOUBLE_EQ(g.static_threshold, 3.5);
  EXPECT_EQ(g.neighbourhood, 2);
  EXPECT_DOUBLE_EQ(g.raytrace_range, 7.0);
  EXPECT_EQ(g.raytrace_beam_stride, 2);
  const auto& p = t.phd;
  EXPECT_DOUBLE_EQ(p.process_noise, 1.5);
  EXPECT_DOUBLE_EQ(p.p_survival, 0.98);
  EXPECT_DOUBLE_EQ(p.p_detect, 0.85);
  EXPECT_DOUBLE_EQ(p.clutter_intensity, 0.03);
  EXPECT_DOUBLE_EQ(p.birth_weight, 0.12);
  EXPECT_DOUBLE_EQ(p.birth_velocity_sigma, 0.9);
  EXPECT_DOUBLE_EQ(p.birth_gate, 9.0);
  EXPECT_DOUBLE_EQ(p.update_gate, 13.0);
  EXPECT_DOUBLE_EQ(p.gate_distance, 1.8);
  EXPECT_DOUBLE_EQ(p.prune_threshold, 2.0e-4);
  EXPECT_DOUBLE_EQ(p.merge_threshold, 3.5);
  EXPECT_DOUBLE_EQ(p.extract_threshold, 0.55);
  EXPECT_DOUBLE_EQ(p.keep_threshold, 0.1);
  EXPECT_DOUBLE_EQ(p.min_variance, 2.0e-6);
  EXPECT_EQ(p.max_components, 200);
  EXPECT_EQ(p.max_measurements, 150);
  EXPECT_EQ(p.max_births, 50);
  EXPECT_EQ(p.max_pairs_per_component, 5);
  EXPECT_DOUBLE_EQ(p.stop_rate, 0.3);
  EXPECT_DOUBLE_EQ(p.start_rate, 0.7);
  EXPECT_DOUBLE_EQ(p.standing_process_noise, 0.02);
  EXPECT_DOUBLE_EQ(p.standing_decay_time, 0.4);
  const auto& n = t.nn;
  EXPECT_DOUBLE_EQ(n.process_noise, 0.8);
  EXPECT_DOUBLE_EQ(n.gate, 8.0);
  EXPECT_DOUBLE_EQ(n.birth_velocity_sigma, 1.1);
  EXPECT_EQ(n.min_hits, 2);
  EXPECT_EQ(n.max_misses, 4);
  EXPECT_EQ(n.max_tracks, 100);
  EXPECT_EQ(n.max_detections, 90);
  EXPECT_DOUBLE_EQ(n.min_variance, 3.0e-6);
  // And the controller builds its tracker from it.
  EXPECT_NO_THROW(rt::Controller{c});
}

TEST_F(ConfigErrors, PeopleTrackerKeyErrors) {
  const std::string est = std::string(kValid) + "estimation:\n  people_tracker:\n";
  expect_contains(error_of(est + "    mode: kalman\n"),
                  "c.yaml:6: estimation.people_tracker.mode = kalman: must be phd_legs_clusters, phd_legs or nn_kalman");
  expect_contains(error_of(est + "    phd: {p_detetc: 0.9}\n"),
                  "c.yaml:6: estimation.people_tracker.phd.p_detetc = p_detetc: unknown key");
  // The beam count and the mount are the laser's: not keys here.
  expect_contains(error_of(est + "    beams: 721\n"), "estimation.people_tracker.beams = beams: unknown key");
  expect_contains(error_of(est + "    laser_x: 0.2\n"), "estimation.people_tracker.laser_x = laser_x: unknown key");
  expect_contains(error_of(est + "    legs: {min_points: many}\n"),
                  "estimation.people_tracker.legs.min_points = many: must be an integer");
  // Range rules, every violation listed.
  const auto m = error_of(est +
                          "    detection_range: 0\n"
                          "    person_radius: -0.2\n"
                          "    legs: {leg_width_min: 0.3, leg_width_max: 0.2}\n"
                          "    clusters: {max_clusters: 0}\n"
                          "    static_grid: {neighbourhood: 5}\n"
                          "    phd: {p_detect: 1.5, keep_threshold: 0.9}\n"
                          "    nn: {max_tracks: 0}\n");
  expect_contains(m, "estimation.people_tracker.detection_range = 0: must be > 0");
  expect_contains(m, "estimation.people_tracker.person_radius = -0.2: must be in (0, 2] m");
  expect_contains(m, "estimation.people_tracker.legs.leg_width_max = 0.2");
  expect_contains(m, "estimation.people_tracker.clusters.max_clusters = 0: must be in [1, 65536]");
  expect_contains(m, "estimation.people_tracker.static_grid.neighbourhood = 5: must be in [0, 3]");
  expect_contains(m, "estimation.people_tracker.phd.p_detect = 1.5: must be in [0, 1]");
  expect_contains(m, "estimation.people_tracker.phd.keep_threshold = 0.9");
  expect_contains(m, "estimation.people_tracker.nn.max_tracks = 0: must be in [1, 4096]");
  // The standing mode's rates: checked only when it is on.
  expect_contains(error_of(est + "    phd: {stop_rate: 0.2, start_rate: 0}\n"),
                  "estimation.people_tracker.phd.start_rate = 0: must be > 0 with the standing mode (stop_rate > 0)");
  expect_contains(error_of(est + "    phd: {stop_rate: -1}\n"),
                  "estimation.people_tracker.phd.stop_rate = -1: must be >= 0 (0: walking only)");
  // Checked in oracle perception too, where the tracker does not run.
  expect_contains(error_of(est + "    phd: {p_detect: 2}\nperception: {mode: oracle}\n"),
                  "estimation.people_tracker.phd.p_detect = 2: must be in [0, 1]");
}

// The leg classifier's model: a missing file is named with its key at load
// time, a corrupt one when the controller is built, both before anything runs;
// a relative path is relative to the YAML file.
TEST_F(ConfigErrors, LegClassifierModelErrors) {
  const std::string est = std::string(kValid) + "estimation:\n  people_tracker:\n    legs:\n      classifier:\n";
  expect_contains(error_of(est + "        model: no_forest.yml.gz\n"),
                  "estimation.people_tracker.legs.classifier.model = " + (dir_.path() / "no_forest.yml.gz").string() +
                      ": no such file");
  expect_contains(error_of(est + "        threshold: 1.5\n"),
                  "estimation.people_tracker.legs.classifier.threshold = 1.5: must be in (0, 1]");
  testing::write_text(dir_.path() / "corrupt.yml.gz", "this is not a forest");
  expect_contains(error_of(est + "        model: corrupt.yml.gz\n"),
                  "leg classifier model " + (dir_.path() / "corrupt.yml.gz").string() + ": ");
  // The shipped model loads, and the controller builds with it.
  const std::string shipped = std::string(CARENAV_SOURCE_DIR) + "/config/tracking/leg_forest.yml.gz";
  EXPECT_EQ(error_of(est + "        model: " + shipped + "\n"), "");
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
