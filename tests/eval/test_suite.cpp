// The suite end to end through the carenav-eval program: same seed and any --jobs
// give a byte-identical summary.json; bad scenarios exit 2 before anything runs.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "scratch_dir.hpp"
#include "carenav/eval/episode.hpp"
#include "carenav/eval/metrics.hpp"
#include "carenav/eval/scenario.hpp"
#include "carenav/eval/suite.hpp"
#include "carenav/rt/controller.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(CARENAV_SOURCE_DIR) / "tests/eval/data";

using carenav::eval::test_support::slurp;

class SuiteTest : public carenav::eval::test_support::ScratchDirTest {
 protected:
  SuiteTest() : ScratchDirTest("carenav-eval-suite") {}
};

TEST_F(SuiteTest, SameSeedAnyJobsGivesIdenticalSummary) {
  const std::string common = "scenarios --suite " + (kData / "tiny_corridor.yaml").string() + " " +
                             (kData / "tiny_crossing.yaml").string() + " --planners gdwa --episodes 3 --seed 7 --quiet";
  std::string err;
  ASSERT_EQ(run(common + " --jobs 1 --out " + (dir_ / "j1").string(), &err), 0) << err;
  ASSERT_EQ(run(common + " --jobs 2 --out " + (dir_ / "j2").string(), &err), 0) << err;
  const std::string a = slurp(dir_ / "j1/summary.json");
  const std::string b = slurp(dir_ / "j2/summary.json");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b) << "summary.json differs between --jobs 1 and --jobs 2";

  const auto j = nlohmann::json::parse(a);
  ASSERT_EQ(j["scenarios"].size(), 2u);
  std::size_t successes = 0;
  for (const auto& s : j["scenarios"]) {
    const auto& eps = s["planners"]["gdwa"]["episodes"];
    ASSERT_EQ(eps.size(), 3u);
    for (const auto& e : eps) {
      successes += e["outcome"] == "success" ? 1u : 0u;
      EXPECT_NE(e["outcome"], "error") << e.dump();
    }
    // Episodes differ from each other (randomised), and have their metrics.
    EXPECT_NE(eps[0]["seed"], eps[1]["seed"]);
    EXPECT_NE(eps[0]["path_length_m"], eps[1]["path_length_m"]);
    EXPECT_EQ(s["planners"]["gdwa"]["aggregate"]["n"], 3);
  }
  EXPECT_GE(successes, 1u) << "the tiny scenarios should be solvable";
  // Another seed is another set of episodes.
  ASSERT_EQ(run("scenarios --suite " + (kData / "tiny_corridor.yaml").string() +
                    " --planners gdwa --episodes 3 --seed 8 --quiet --jobs 2 --out " + (dir_ / "s8").string(),
                &err),
            0)
      << err;
  const auto j8 = nlohmann::json::parse(slurp(dir_ / "s8/summary.json"));
  EXPECT_NE(j8["scenarios"][0]["planners"]["gdwa"]["episodes"][0]["seed"],
            j["scenarios"][0]["planners"]["gdwa"]["episodes"][0]["seed"]);
  // The other outputs.
  const std::string md = slurp(dir_ / "j1/summary.md");
  EXPECT_NE(md.find("## tiny_corridor"), std::string::npos) << md;
  EXPECT_NE(md.find("| gdwa | 3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("## Overall"), std::string::npos) << md;
  EXPECT_GT(fs::file_size(dir_ / "j1/tiny_corridor_trajectories.png"), 1000u);
  EXPECT_GT(fs::file_size(dir_ / "j1/outcomes.png"), 1000u);
  EXPECT_NE(slurp(dir_ / "j1/run.json").find("episodes_per_s"), std::string::npos);
}

TEST_F(SuiteTest, BadScenarioExitsTwoBeforeRunning) {
  const fs::path bad = dir_ / "bad.yaml";
  std::ofstream(bad) << "scenario: {name: bad, base: " << (fs::path(CARENAV_SOURCE_DIR) / "config/sim.yaml").string()
                     << "}\nstart: {x: {uniform: [1, 2, 3]}, y: 10}\n";
  std::string err;
  EXPECT_EQ(run("scenarios --suite " + bad.string() + " " + (kData / "tiny_corridor.yaml").string() +
                    " --planners gdwa --episodes 2 --quiet --out " + (dir_ / "o").string(),
                &err),
            2);
  EXPECT_NE(err.find(bad.string()), std::string::npos) << err;
  EXPECT_NE(err.find("start.x.uniform"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "o/summary.json"));
  // A start inside a wall (checked by building episode 0's controller).
  std::ofstream(bad) << "scenario: {name: bad, base: " << (fs::path(CARENAV_SOURCE_DIR) / "config/sim.yaml").string()
                     << "}\nstart: {x: 0.0, y: 0.0}\n";
  EXPECT_EQ(run("scenarios --suite " + bad.string() + " --planners gdwa --episodes 2 --quiet --out " +
                    (dir_ / "o").string(),
                &err),
            2);
  EXPECT_NE(err.find("start = "), std::string::npos) << err;
  EXPECT_NE(err.find(bad.string()), std::string::npos) << err;
  // Usage errors.
  EXPECT_EQ(run("scenarios --planners nope --suite " + (kData / "tiny_corridor.yaml").string(), &err), 2);
  EXPECT_NE(err.find("unknown planner"), std::string::npos) << err;
  EXPECT_EQ(run("scenarios --episodes 0", &err), 2);
  EXPECT_EQ(run("scenarios --jobs x", &err), 2);
  EXPECT_EQ(run("scenarios --bogus", &err), 2);
  EXPECT_EQ(run("nonsense", &err), 2);
  EXPECT_EQ(run("scenarios --suite " + (dir_ / "nowhere").string(), &err), 2);
  EXPECT_EQ(run("scenarios --help"), 0);
}

TEST_F(SuiteTest, ScenarioWithMissingDataIsSkippedWithAMessage) {
  const fs::path s = dir_ / "needs.yaml";
  std::ofstream(s) << "scenario: {name: needs_data, base: " << (fs::path(CARENAV_SOURCE_DIR) / "config/sim.yaml").string()
                   << ", requires: [pedestrians/none.csv]}\n";
  std::string err;
  ASSERT_EQ(run("scenarios --suite " + s.string() + " " + (kData / "tiny_corridor.yaml").string() +
                    " --planners gdwa --episodes 1 --quiet --data " + dir_.string() + " --out " + (dir_ / "o").string(),
                &err),
            0)
      << err;
  EXPECT_NE(err.find("skipped needs_data"), std::string::npos) << err;
  EXPECT_NE(err.find("pedestrians/none.csv"), std::string::npos) << err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "o/summary.json"));
  EXPECT_TRUE(j["scenarios"][0].contains("skipped"));
  EXPECT_EQ(j["scenarios"][1]["planners"]["gdwa"]["aggregate"]["n"], 1);
}

TEST(Episode, RecordedDistanceAgreesWithTheSimulator) {
  // The metrics use the 10 Hz recording; the simulator measures every physics tick
  // with the same definition. The recording can only be farther, and not by much.
  const Scenario s = load_scenario(kData / "tiny_corridor.yaml");
  const rt::ControllerConfig cfg = instantiate(s, {});
  rt::Controller c(cfg);
  const rt::RunResult r = c.run({});
  const EpisodeMetrics m = compute_metrics(cfg, c.map(), r);
  ASSERT_NE(r.min_person_distance_m, -1.0) << "nobody met: the scenario should have a person";
  ASSERT_TRUE(std::isfinite(m.min_person_distance_m));
  EXPECT_GE(m.min_person_distance_m, r.min_person_distance_m - 1e-9);
  // Closing at up to ~2 m/s, the 0.1 s samples miss at most ~0.2 m.
  EXPECT_LT(m.min_person_distance_m, r.min_person_distance_m + 0.25);
  // Recording arrays are aligned.
  ASSERT_EQ(r.recording.twist.size(), r.recording.times.size());
  for (const auto& p : r.recording.people) EXPECT_EQ(p.size(), r.recording.times.size());
  EXPECT_GT(m.share_within_12, 0.0);
  EXPECT_GE(m.share_within_12, m.share_within_045);
  EXPECT_GT(m.jerk_max, 0.0);
  if (m.outcome == EpisodeOutcome::Success) {
    EXPECT_GT(m.path_ratio, 0.98);
    EXPECT_LT(m.path_ratio, 1.5);
  }
}

TEST(Episode, ContactSpeedSaysWhetherTheRobotWasStanding) {
  // A run turned into a person collision at sample k: the metric is the recorded
  // true speed there, and the aggregate counts the standing contacts.
  const Scenario s = load_scenario(kData / "tiny_corridor.yaml");
  const rt::ControllerConfig cfg = instantiate(s, {});
  rt::Controller c(cfg);
  rt::RunResult r = c.run({});
  ASSERT_GT(r.recording.times.size(), 20u);
  EXPECT_TRUE(std::isnan(compute_metrics(cfg, c.map(), r).contact_speed_mps)) << "no collision, no contact speed";
  const std::size_t k = 10;
  r.outcome = rt::Outcome::Collision;
  hal::sim::CollisionEvent ev;
  ev.kind = hal::sim::CollisionKind::Person;
  ev.person_id = 1;
  ev.t = r.recording.times[k] + 1;  // just after the sample
  r.collisions = {ev};
  r.recording.twist[k].v = -0.4;
  const EpisodeMetrics moving = compute_metrics(cfg, c.map(), r);
  EXPECT_EQ(moving.outcome, EpisodeOutcome::CollisionPerson);
  EXPECT_DOUBLE_EQ(moving.contact_speed_mps, 0.4);
  r.recording.twist[k].v = 0.0;
  const EpisodeMetrics standing = compute_metrics(cfg, c.map(), r);
  EXPECT_DOUBLE_EQ(standing.contact_speed_mps, 0.0);
  const Aggregate a = aggregate({&moving, &standing, &standing});
  EXPECT_EQ(a.counts[static_cast<std::size_t>(EpisodeOutcome::CollisionPerson)], 3u);
  EXPECT_EQ(a.person_contacts_standing, 2u);
}

}  // namespace
}  // namespace carenav::eval
