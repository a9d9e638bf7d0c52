// The hindsight bound: the recorded future is the episode's own people; a path is
// found around a walker coming head-on (the straight drive touches them, the
// found path's replay does not); a goal somebody stands on for good is not
// reachable; robot-triggered walkers and bad options are refused by name; the
// command line compares with a suite's summary.json and refuses another seed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "scratch_dir.hpp"
#include "carenav/eval/episode.hpp"
#include "carenav/eval/hindsight.hpp"
#include "carenav/eval/scenario.hpp"
#include "carenav/eval/suite.hpp"
#include "carenav/hal/map/map_file.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;
using test_support::slurp;

const fs::path kSource = fs::path(CARENAV_SOURCE_DIR);

class HindsightTest : public test_support::ScratchDirTest {
 protected:
  HindsightTest() : ScratchDirTest("carenav-eval-hindsight") {}
  /// The open square (free x, y in −6..6), robot at (−4, 0) heading east to (4, 0).
  fs::path square(const std::string& name, const std::string& people, double duration = 30.0,
                  const std::string& goal_x = "4.0") const {
    return write(name + ".yaml", "scenario: {name: " + name + ", base: " + (kSource / "config/sim.yaml").string() +
                                     "}\nmap: " + (kSource / "config/maps/square.yaml").string() +
                                     "\nduration_s: " + std::to_string(duration) +
                                     "\nstart: {x: -4.0, y: 0.0, yaw_deg: 0}\ngoals: [{x: " + goal_x + ", y: 0.0}]\npeople: " +
                                     people + "\n");
  }
  static rt::ControllerConfig episode(const fs::path& scenario, const std::string& planner = "pa",
                                      std::size_t i = 0) {
    const PlannerSpec spec = parse_planner(planner);
    SuiteOptions suite;
    return instantiate(load_scenario(scenario), suite_episode_spec(suite, i, &spec));
  }
};

constexpr const char* kHeadOn = "{walkers: [{waypoints: [[4.0, 0.0], [-5.5, 0.0]], speed: 1.0}]}";

TEST_F(HindsightTest, RecordedFutureIsTheEpisodesOwnPeople) {
  // The circle crossing's people (a social-force crowd that ignores the robot) as
  // an episode with a planner recorded them, against the future recorded with the
  // robot standing: the same positions at every recorded sample.
  const rt::ControllerConfig cfg = episode(kSource / "config/scenarios/09_circle_crossing.yaml", "gdwa-mo", 3);
  EpisodeRecording rec;
  (void)run_episode(cfg, nullptr, nullptr, &rec);
  ASSERT_TRUE(rec.ran);
  const auto& truth = rec.result.recording;
  ASSERT_GT(truth.times.size(), 20u);
  const OccupancyGrid map = hal::load_map_server(cfg.map);
  const PeopleFuture f = record_people_future(cfg, map, 0.1);
  ASSERT_TRUE(f.robot_dependent.empty()) << f.robot_dependent;
  ASSERT_EQ(static_cast<std::size_t>(f.people), truth.people.size());
  std::size_t compared = 0;
  for (std::size_t k = 0; k < truth.times.size(); ++k) {
    const double t = to_seconds(truth.times[k]);
    const int s = static_cast<int>(std::lround(t / 0.1));
    if (std::abs(s * 0.1 - t) > 1e-9 || s >= f.samples) continue;
    for (int j = 0; j < f.people; ++j) {
      const Eigen::Vector2d& p = truth.people[static_cast<std::size_t>(j)][k];
      if (!p.allFinite()) continue;
      EXPECT_LT((f.at(s, j) - p).norm(), 1e-9) << "person " << j << " at " << t << " s";
      ++compared;
    }
  }
  EXPECT_GT(compared, 100u);
}

TEST_F(HindsightTest, HeadOnWalkerIsAvoidedAndTheReplayCertifiesIt) {
  const rt::ControllerConfig cfg = episode(square("head_on", kHeadOn));
  const OccupancyGrid map = hal::load_map_server(cfg.map);
  const PeopleFuture f = record_people_future(cfg, map, 0.1);
  ASSERT_EQ(f.people, 1);
  HindsightConfig hc;

  // Driving straight at full speed meets the walker: the replay says so, by name.
  HindsightResult straight;
  EXPECT_FALSE(replay_hindsight(cfg, map, hc, std::vector<HindsightCommand>(30, {0.8, 0.0}), straight));
  EXPECT_NE(straight.detail.find("person 1 touched"), std::string::npos) << straight.detail;

  const HindsightResult r = search_hindsight(cfg, map, f, hc);
  ASSERT_EQ(r.status, HindsightStatus::Avoidable) << r.detail;
  EXPECT_GT(r.min_gap_m, 0.0);
  EXPECT_GT(r.arrival_s, 8.0 / 0.8);  // it must leave the line: slower than the straight 10 s
  EXPECT_LT(r.arrival_s, 20.0);
  ASSERT_FALSE(r.commands.empty());
  // The search's own poses keep the margin from the walker at every check.
  const double reach = cfg.world.robot.footprint.radius + f.radius[0] + hc.margin;
  ASSERT_LE(r.path.size(), r.commands.size() * 4 + 1);
  ASSERT_GT(r.path.size(), (r.commands.size() - 1) * 4 + 1);
  for (std::size_t k = 1; k < r.path.size(); ++k) {
    EXPECT_GE((r.path[k].translation() - f.at(static_cast<int>(k), 0)).norm(), reach - 1e-9) << k;
  }
  // Deterministic: the same episode gives the same path.
  const HindsightResult again = search_hindsight(cfg, map, f, hc);
  EXPECT_EQ(again.expansions, r.expansions);
  EXPECT_EQ(again.arrival_s, r.arrival_s);
}

TEST_F(HindsightTest, GoalSomebodyStandsOnIsNotReachable) {
  // 1 m to the goal in 3 s, with primitives of 1 s: a lattice small enough to exhaust.
  HindsightConfig hc;
  hc.primitive_s = 1.0;
  const auto status = [&](const std::string& people, const HindsightConfig& c) {
    const rt::ControllerConfig cfg = episode(square("taken", people, 3.0, "-3.0"));
    const OccupancyGrid map = hal::load_map_server(cfg.map);
    return search_hindsight(cfg, map, record_people_future(cfg, map, 0.1), c);
  };
  EXPECT_EQ(status("{walkers: []}", hc).status, HindsightStatus::Avoidable);  // nobody there: reachable
  const HindsightResult r = status("{walkers: [{waypoints: [[-3.0, 0.0]]}]}", hc);
  EXPECT_EQ(r.status, HindsightStatus::NotFound);
  EXPECT_GT(r.expansions, 25u);
  // With a budget below that, it is undecided, not "not found".
  hc.max_expansions = 10;
  EXPECT_EQ(status("{walkers: [{waypoints: [[-3.0, 0.0]]}]}", hc).status, HindsightStatus::Budget);
}

TEST_F(HindsightTest, PeopleWhoReactToTheRobotAreNotApplicable) {
  const rt::ControllerConfig cfg = episode(
      square("triggered", "{walkers: [{waypoints: [[0.0, 3.0], [0.0, -3.0]], trigger_distance: 2.0}]}"));
  const OccupancyGrid map = hal::load_map_server(cfg.map);
  const PeopleFuture f = record_people_future(cfg, map, 0.1);
  EXPECT_NE(f.robot_dependent.find("walker 0 waits for the robot"), std::string::npos) << f.robot_dependent;
  const HindsightResult r = search_hindsight(cfg, map, f, HindsightConfig{});
  EXPECT_EQ(r.status, HindsightStatus::NotApplicable);
  EXPECT_EQ(r.detail, f.robot_dependent);
}

TEST_F(HindsightTest, BadSearchOptionsNameTheKeyAndTheRule) {
  const rt::ControllerConfig cfg = episode(square("bad", kHeadOn));
  const OccupancyGrid map = hal::load_map_server(cfg.map);
  const PeopleFuture f = record_people_future(cfg, map, 0.1);
  HindsightConfig hc;
  hc.primitive_s = 0.35;
  try {
    (void)search_hindsight(cfg, map, f, hc);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hindsight.primitive_s = 0.35: must be a whole multiple of check_period_s"),
              std::string::npos)
        << e.what();
  }
  hc = {};
  hc.check_period_s = 0.2;  // the people were recorded every 0.1 s
  hc.primitive_s = 0.4;
  EXPECT_THROW((void)search_hindsight(cfg, map, f, hc), ConfigError);
}

TEST_F(HindsightTest, CommandLineComparesWithASuiteRunOfTheSameSeed) {
  const fs::path scenario = square("cli", kHeadOn, 20.0);
  // A walker far off the line who waits for the robot: the bound cannot judge it.
  const fs::path waits = square("waits", "{walkers: [{waypoints: [[0.0, 5.0], [1.0, 5.0]], trigger_distance: 1.0}]}", 20.0);
  const fs::path suite_out = dir_ / "suite";
  std::string err;
  ASSERT_EQ(run("scenarios --suite " + scenario.string() + " " + waits.string() +
                    " --planners gdwa --episodes 2 --jobs 1 --quiet --out " + suite_out.string(),
                &err),
            0)
      << err;
  const fs::path out = dir_ / "h";
  const std::string args = "hindsight --suite " + scenario.string() + " " + waits.string() +
                           " --episodes 2 --jobs 2 --quiet --out " +
                           out.string() + " --compare " + (suite_out / "summary.json").string();
  ASSERT_EQ(run(args, &err), 0) << err;
  const std::string md = slurp(out / "hindsight.md");
  const std::string json = slurp(out / "hindsight.json");
  EXPECT_NE(md.find("| cli | 2 | 2 (100 %) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| waits | 2 | 0 (0 %) | 0 | 0 | 0 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("waits: not applicable (walker 0 waits for the robot"), std::string::npos) << md;
  // gdwa's outcomes by hindsight status: the head-on episodes are avoidable, whatever gdwa did.
  EXPECT_NE(md.find("| gdwa | success | "), std::string::npos) << md;
  EXPECT_EQ(md.find("| gdwa | collision_person | 2 | 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Of the 2 episodes the bound cannot judge, 2 were driven to the goal without contact"),
            std::string::npos)
      << md;
  const auto j = nlohmann::json::parse(json);
  EXPECT_EQ(j["scenarios"][0]["episodes"][1]["status"], "avoidable");
  ASSERT_EQ(run(args, &err), 0) << err;  // whatever the threads did, the same files
  EXPECT_EQ(slurp(out / "hindsight.md"), md);
  EXPECT_EQ(slurp(out / "hindsight.json"), json);

  EXPECT_EQ(run("hindsight --suite " + scenario.string() + " --episodes 2 --seed 7 --quiet --out " + out.string() +
                    " --compare " + (suite_out / "summary.json").string(),
                &err),
            2);
  EXPECT_NE(err.find("--compare: suite seed 1 differs from --seed 7"), std::string::npos) << err;
  EXPECT_EQ(run("hindsight --margin -1", &err), 2);
  EXPECT_NE(err.find("--margin -1: must be in [0, 1) m"), std::string::npos) << err;
  EXPECT_EQ(run("hindsight --frobnicate", &err), 2);
  EXPECT_NE(err.find("unknown option --frobnicate"), std::string::npos) << err;
}

}  // namespace
}  // namespace carenav::eval
