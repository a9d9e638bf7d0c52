// The laser people tracker in the controller (issue 5): in `pipeline` perception
// the estimation stage tracks people on every scan and the planner's people are
// the tracks. Checked against the simulator's truth in the ward: after a warm-up,
// most people the laser can see within 10 m are tracked within 0.5 m and most
// tracks are people;
// gdwa-mo loads and drives on the tracks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"
#include "carenav/rt/wiring.hpp"
#include "scenario_util.hpp"

namespace carenav {
namespace {

const std::string kSimYaml = std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml";

/// The people of the snapshot each planner cycle used (the planner's front buffer).
class PlannerPeople final : public rt::StageObserver {
 public:
  explicit PlannerPeople(const rt::Wiring& w) : wiring_(w) {}
  void after(const rt::Stage& s) override {
    if (std::string_view(s.name()) != "planner") return;
    const auto& snap = wiring_.snapshot.read();
    if (snap.people_stamp == 0 || snap.people_stamp == last_) return;
    last_ = snap.people_stamp;
    samples.push_back({snap.people_stamp, std::vector<PersonEstimate>(snap.people.begin(), snap.people.end())});
  }
  struct Sample {
    TimeNs t;
    std::vector<PersonEstimate> people;
  };
  std::vector<Sample> samples;

 private:
  const rt::Wiring& wiring_;
  TimeNs last_ = 0;
};

struct Score {
  std::size_t truth = 0, matched = 0;    ///< truth people within range / tracked within the gate
  std::size_t tracks = 0, true_tracks = 0;  ///< tracks within range / matched to a person
  double recall() const { return truth ? static_cast<double>(matched) / static_cast<double>(truth) : 0.0; }
  double precision() const { return tracks ? static_cast<double>(true_tracks) / static_cast<double>(tracks) : 0.0; }
};

/// Truth at t by linear interpolation of the run's recording (NaN: not active).
Eigen::Vector2d lerp(const std::vector<Eigen::Vector2d>& path, const std::vector<TimeNs>& times, std::size_t k, TimeNs t) {
  const double a = static_cast<double>(t - times[k]) / static_cast<double>(times[k + 1] - times[k]);
  return (1.0 - a) * path[k] + a * path[k + 1];
}

/// Whether the laser at X_map_laser can see a person at p: inside the field of
/// view and no occupied map cell on the line to the body (other people may still
/// hide them: those count as misses).
bool visible(const OccupancyGrid& map, const Pose2& X_map_laser, double half_fov, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - X_map_laser.translation();
  const double bearing = std::remainder(std::atan2(d.y(), d.x()) - X_map_laser.yaw, 2.0 * M_PI);
  if (std::abs(bearing) > half_fov) return false;
  const double len = d.norm() - 0.3;  // up to the body's near side
  for (double s = 0.0; s < len; s += 0.5 * map.geometry.resolution) {
    const Eigen::Vector2d q = X_map_laser.translation() + d.normalized() * s;
    const Eigen::Vector2i c = map.geometry.cell(q.x(), q.y());
    if (!map.geometry.contains(c.x(), c.y()) || map.at(c.x(), c.y()) == kCellOccupied) return false;
  }
  return true;
}

/// One-to-one greedy matching (nearest pairs first) within `gate` metres; the number of pairs.
std::size_t match(const std::vector<Eigen::Vector2d>& truth, const std::vector<Eigen::Vector2d>& tracks, double gate) {
  struct Pair {
    double d;
    std::size_t i, j;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    for (std::size_t j = 0; j < tracks.size(); ++j) {
      const double d = (truth[i] - tracks[j]).norm();
      if (d <= gate) pairs.push_back({d, i, j});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.d < y.d; });
  std::vector<bool> ti(truth.size()), tj(tracks.size());
  std::size_t matched = 0;
  for (const auto& p : pairs) {
    if (ti[p.i] || tj[p.j]) continue;
    ti[p.i] = tj[p.j] = true;
    ++matched;
  }
  return matched;
}

/// Recall over the truth people the laser can see within `range` of the true
/// robot; precision over the tracks within that range.
Score score(const rt::RunResult& r, const PlannerPeople& seen, const OccupancyGrid& map, const rt::ControllerConfig& cfg,
            TimeNs warm_up, double range, double gate) {
  Score s;
  const auto& rec = r.recording;
  const double half_fov = 0.5 * cfg.world.laser.fov_deg * M_PI / 180.0;
  for (const auto& sample : seen.samples) {
    if (sample.t < warm_up) continue;
    const auto it = std::upper_bound(rec.times.begin(), rec.times.end(), sample.t);
    if (it == rec.times.begin() || it == rec.times.end()) continue;
    const auto k = static_cast<std::size_t>(it - rec.times.begin() - 1);
    const double a = static_cast<double>(sample.t - rec.times[k]) / static_cast<double>(rec.times[k + 1] - rec.times[k]);
    const Eigen::Vector2d robot = (1.0 - a) * rec.robot[k].translation() + a * rec.robot[k + 1].translation();
    const Pose2 X_map_laser = Pose2{robot.x(), robot.y(), rec.robot[k].yaw}.compose(cfg.world.laser.X_base_laser);
    std::vector<Eigen::Vector2d> truth, anyone, tracks;  // anyone: in range, seen or not
    for (const auto& path : rec.people) {
      const Eigen::Vector2d p = lerp(path, rec.times, k, sample.t);
      if (!p.allFinite() || (p - robot).norm() > range + gate) continue;
      anyone.push_back(p);
      if ((p - robot).norm() <= range && visible(map, X_map_laser, half_fov, p)) truth.push_back(p);
    }
    for (const auto& q : sample.people) {
      if ((q.p_map - robot).norm() <= range) tracks.push_back(q.p_map);
    }
    s.truth += truth.size();
    s.matched += match(truth, tracks, gate);
    // A track is a person's when it is near one, even one a wall or another person
    // hides now (tracks outlive short occlusions).
    s.tracks += tracks.size();
    s.true_tracks += match(anyone, tracks, gate);
  }
  return s;
}

struct TrackedRun {
  rt::RunResult result;
  std::vector<PlannerPeople::Sample> samples;
  Score score;
};

TrackedRun run_tracked(const rt::ControllerConfig& cfg) {
  rt::Controller c(cfg);
  PlannerPeople seen(c.replay_parts().wiring);
  rt::RunOptions o;
  o.observer = &seen;
  TrackedRun out;
  out.result = c.run(o);
  out.score = score(out.result, seen, c.map(), cfg, 3 * kNsPerSecond, 10.0, 0.5);
  out.samples = std::move(seen.samples);
  return out;
}

TEST(PeopleTracking, TracksAreNearTheTruePeopleInTheWard) {
  rt::ControllerConfig cfg = rt::load_controller_config(kSimYaml);
  ASSERT_EQ(cfg.perception.mode, "pipeline");
  cfg.duration_s = 60.0;
  const auto run = run_tracked(cfg);
  const auto& t = run.result.people_tracker;
  ASSERT_TRUE(t.enabled);
  EXPECT_TRUE(t.map_registered);
  EXPECT_GT(t.stats.scans_accepted, 1000u);
  EXPECT_EQ(t.stats.rejected_beam_count + t.stats.rejected_bad_pose + t.stats.rejected_time_backwards, 0u);
  EXPECT_EQ(t.phd.capped, 0u);
  EXPECT_GT(t.max_tracks, 2u);
  const Score& s = run.score;
  ASSERT_GT(s.truth, 300u) << "people in view within 10 m over the run";
  std::printf("people tracking in the ward: recall %.3f (%zu / %zu), precision %.3f (%zu / %zu)\n", s.recall(), s.matched,
              s.truth, s.precision(), s.true_tracks, s.tracks);
  EXPECT_GE(s.recall(), 0.8) << "people in view within 10 m tracked within 0.5 m";
  EXPECT_GE(s.precision(), 0.8) << "tracks within 10 m that are a person";
}

TEST(PeopleTracking, TheScoreFailsWithoutTracks) {
  // The check above can fail: an oracle that drops every person scores zero
  // recall against the same truth.
  rt::ControllerConfig cfg = rt::load_controller_config(kSimYaml);
  cfg.duration_s = 10.0;
  cfg.perception.mode = "oracle";
  cfg.perception.oracle.dropout_probability = 1.0;  // every person dropped
  const auto run = run_tracked(cfg);
  EXPECT_FALSE(run.result.people_tracker.enabled);
  EXPECT_GT(run.score.truth, 50u);
  EXPECT_EQ(run.score.matched, 0u);
}

TEST(PeopleTracking, GdwaMoRunsOnTheTracks) {
  // Loaded from YAML (the load-time rule that used to refuse gdwa-mo + pipeline).
  testing::TempDir dir("people-gdwa-mo");
  std::ifstream in(kSimYaml);
  std::ostringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const auto map_at = yaml.find("map: maps/ward.yaml");
  ASSERT_NE(map_at, std::string::npos);
  yaml.replace(map_at, std::string("map: maps/ward.yaml").size(),
               "map: " + (std::filesystem::path(kSimYaml).parent_path() / "maps/ward.yaml").string());
  const auto at = yaml.find("  variant: gdwa ");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, std::string("  variant: gdwa ").size(), "  variant: gdwa-mo ");
  const rt::ControllerConfig cfg = rt::load_controller_config(testing::write_text(dir.path() / "mo.yaml", yaml));
  ASSERT_EQ(cfg.planner.variant, "gdwa-mo");
  ASSERT_EQ(cfg.perception.mode, "pipeline");
  const auto run = run_tracked(cfg);
  // It runs on the tracks. (Where it ends is the planner's business: in this ward
  // gdwa-mo meets the walker coming down the corridor with the oracle's people too.)
  EXPECT_GT(run.result.planner_cycles, 100u);
  EXPECT_TRUE(run.result.people_tracker.enabled);
  const auto with_people = std::count_if(run.samples.begin(), run.samples.end(),
                                         [](const PlannerPeople::Sample& s) { return !s.people.empty(); });
  EXPECT_GT(with_people, 50) << "planner cycles that saw tracked people";
  std::printf("gdwa-mo on the tracks: recall %.3f, precision %.3f, %s\n", run.score.recall(), run.score.precision(),
              rt::to_string(run.result.outcome));
  EXPECT_GE(run.score.recall(), 0.8);
}

}  // namespace
}  // namespace carenav
