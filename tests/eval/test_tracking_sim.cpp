// carenav-eval tracking-sim: the data-set folders read back through the recorded
// scans reader, the truth is the simulator's in the laser frame (one scan checked
// by hand), runs are byte-identical, and bad arguments give clear errors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "scratch_dir.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/people/people_tracker.hpp"
#include "carenav/eval/tracking_sim.hpp"
#include "carenav/hal/laser/recorded_scans.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::ostringstream os;
  os << is.rdbuf();
  return os.str();
}

/// Data rows (comments and the header skipped), split at commas.
std::vector<std::vector<std::string>> rows(const fs::path& p) {
  std::ifstream is(p);
  std::vector<std::vector<std::string>> out;
  std::string line;
  bool header = true;
  while (std::getline(is, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    out.push_back(f);
  }
  return out;
}

struct GtRow {
  double t, x, y;
  int id;
  std::string frame;
  std::size_t scan;
};
std::vector<GtRow> gt_rows(const fs::path& folder) {
  std::vector<GtRow> out;
  for (const auto& r : rows(folder / "people_gt.csv")) {
    out.push_back({std::stod(r.at(0)), std::stod(r.at(2)), std::stod(r.at(3)), std::stoi(r.at(1)), r.at(4),
                   static_cast<std::size_t>(std::stoul(r.at(5)))});
  }
  return out;
}

class TrackingSimTest : public carenav::eval::test_support::ScratchDirTest {
 protected:
  TrackingSimTest() : ScratchDirTest("carenav-tracking-sim") {}

  /// A trajectory file: id → samples (t, x, y).
  fs::path write_trajectories(const std::map<int, std::vector<Eigen::Vector3d>>& tracks) {
    const fs::path p = dir_ / "people.csv";
    std::ofstream os(p);
    os << "# test trajectories\nt_s,id,x_m,y_m\n";
    for (const auto& [id, samples] : tracks) {
      for (const auto& s : samples) os << s.x() << "," << id << ".0," << s.y() << "," << s.z() << "\n";
    }
    return p;
  }

  /// A short standing data set, scene frame = file frame, 721 beams over 180°.
  TrackingSimConfig config(const fs::path& trajectories) const {
    TrackingSimConfig c;
    c.name = "set";
    c.trajectories = trajectories;
    c.duration_s = 8.0;
    c.auto_centre = false;
    c.laser.beams = 721;
    c.laser.fov_deg = 180.0;
    c.laser.range_max = 20.0;
    return c;
  }

};

// A person 5 m straight ahead of a laser that looks along +y of the map: the
// annotation is (5, 0) in the laser frame and the beams around 0 rad hit the
// nearer leg (the person faces +x, so seen from the laser its legs are one
// behind the other, 4.9 and 5.1 m away, radius 0.06 m).
TEST_F(TrackingSimTest, PersonStraightAheadAppearsAtTheRightBeamAndRange) {
  // Walks 0.2 m along +x over 10 s: at t = 5 s it is at (1.0, 7.2); the legs barely swing.
  TrackingSimConfig c = config(write_trajectories({{4, {{0.0, 0.9, 7.2}, {10.0, 1.1, 7.2}}}}));
  c.robot_start = {1.0, 2.0, 0.5 * std::numbers::pi};  // laser 0.2 m ahead: at (1, 2.2), facing +y
  const TrackingSimSummary s = write_tracking_sim(c, dir_);
  ASSERT_EQ(s.scans, 80u);
  const hal::laser::RecordedScans scans = hal::laser::load_recorded_scans(s.folder / "scans.csv");
  ASSERT_EQ(scans.beams, 721u);
  const std::size_t ahead = 360;
  EXPECT_NEAR(scans.angle_min + scans.angle_increment * static_cast<double>(ahead), 0.0, 1e-6);
  const std::size_t k = 50;  // t = 5 s
  EXPECT_NEAR(scans.t_s[k], 5.0, 1e-9);
  EXPECT_NEAR(scans.scan(k)[ahead], 4.9 - 0.06, 0.05);  // 1 cm noise
  int hits = 0;
  for (std::size_t i = 0; i < scans.beams; ++i) {
    const float r = scans.scan(k)[i];
    if (std::isfinite(r)) {
      ++hits;
      EXPECT_NEAR(static_cast<double>(i), static_cast<double>(ahead), 3.0) << "beam " << i << " range " << r;
    }
  }
  EXPECT_GE(hits, 3);  // asin(0.06 / 4.9) = 0.70°: ±2 beams of 0.25° (a dropout may take one)

  bool found = false;
  for (const GtRow& g : gt_rows(s.folder)) {
    EXPECT_EQ(g.frame, "laser");
    EXPECT_EQ(g.id, 1);  // the simulator's person id, not the file's
    if (g.scan != k) continue;
    found = true;
    EXPECT_NEAR(g.t, 5.0, 1e-9);
    EXPECT_NEAR(g.x, 5.0, 1e-6);
    EXPECT_NEAR(g.y, 0.0, 1e-6);
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(s.gt_rows, 80u);  // in view and visible in every scan
}

TEST_F(TrackingSimTest, FolderRoundTripsThroughTheRecordedScansReader) {
  TrackingSimConfig c = config(write_trajectories({{1, {{0.0, 3.0, -2.0}, {8.0, 3.0, 2.0}}},
                                                   {2, {{1.0, 6.0, 3.0}, {7.0, 1.0, 3.0}}}}));
  c.path = RobotPath::kLine;
  c.robot_start = {-1.0, 0.0, 0.0};
  for (const bool gzip : {false, true}) {
    c.gzip = gzip;
    c.name = gzip ? "gz" : "plain";
    const TrackingSimSummary s = write_tracking_sim(c, dir_);
    const fs::path scans_file = s.folder / (gzip ? "scans.csv.gz" : "scans.csv");
    ASSERT_TRUE(fs::exists(scans_file));
    const hal::laser::RecordedScans scans = hal::laser::load_recorded_scans(scans_file);
    EXPECT_EQ(scans.size(), s.scans);
    EXPECT_EQ(scans.beams, 721u);
    EXPECT_NEAR(scans.angle_min, -0.5 * std::numbers::pi, 1e-6);
    EXPECT_NEAR(scans.angle_increment, std::numbers::pi / 720.0, 1e-7);
    EXPECT_DOUBLE_EQ(scans.range_max, 20.0);
    EXPECT_DOUBLE_EQ(scans.scan_time, 0.1);
    EXPECT_NO_THROW((void)scans.geometry());

    // scan_geometry.txt has the same keys and values as the scans' header.
    std::map<std::string, std::string> geo;
    std::istringstream gs(slurp(s.folder / "scan_geometry.txt"));
    for (std::string line; std::getline(gs, line);) {
      const auto colon = line.find(": ");
      if (line.empty() || line[0] == '#' || colon == std::string::npos) continue;
      geo[line.substr(0, colon)] = line.substr(colon + 2);
    }
    EXPECT_EQ(geo["frame_id"], "laser");
    EXPECT_EQ(std::stoul(geo["num_ranges"]), scans.beams);
    EXPECT_DOUBLE_EQ(std::stod(geo["angle_min"]), scans.angle_min);
    EXPECT_DOUBLE_EQ(std::stod(geo["angle_increment"]), scans.angle_increment);

    // Every scan is annotated; people_gt points at real scans; odometry is 100 Hz.
    const auto ann = rows(s.folder / "annotated_scans.csv");
    ASSERT_EQ(ann.size(), s.scans);
    for (std::size_t i = 0; i < ann.size(); ++i) EXPECT_EQ(ann[i].at(0), std::to_string(i));
    const auto gt = gt_rows(s.folder);
    EXPECT_EQ(gt.size(), s.gt_rows);
    EXPECT_GT(gt.size(), 0u);
    for (const GtRow& g : gt) {
      ASSERT_LT(g.scan, scans.size());
      EXPECT_DOUBLE_EQ(g.t, scans.t_s[g.scan]);
    }
    const auto odom = rows(s.folder / "odom.csv");
    EXPECT_EQ(odom.size(), 800u);
    for (const auto& r : odom) EXPECT_EQ(r.size(), 7u);
    const std::string frames = slurp(s.folder / "frames.txt");
    EXPECT_NE(frames.find("\nparent child x y z qx qy qz qw roll pitch yaw\nbase_link laser 0.2 0 0 0 0 0 1 0 0 0\n"),
              std::string::npos)
        << frames;
  }
  // The gzip folder holds the same scans (NaN where the other has NaN).
  const auto plain = hal::laser::load_recorded_scans(dir_ / "plain" / "scans.csv").ranges;
  const auto gz = hal::laser::load_recorded_scans(dir_ / "gz" / "scans.csv.gz").ranges;
  ASSERT_EQ(plain.size(), gz.size());
  std::size_t nan = 0;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    if (std::isnan(plain[i])) ++nan;
    ASSERT_TRUE(plain[i] == gz[i] || (std::isnan(plain[i]) && std::isnan(gz[i]))) << i;
  }
  EXPECT_GT(nan, 0u);  // 0.2 % dropouts
}

// A standing person seen from a robot driving past on a straight line (exact
// odometry): the annotation in the laser frame, moved by the odometry pose, is the
// person's fixed position at every scan.
TEST_F(TrackingSimTest, AnnotationsFollowTheMovingRobotsLaserFrame) {
  TrackingSimConfig c = config(write_trajectories({{1, {{0.0, 4.0, 2.0}, {8.0, 4.0, 2.0}}}}));
  c.path = RobotPath::kLine;
  c.robot_start = {0.0, 0.0, 0.0};
  c.odom = OdomSource::kExact;
  c.laser.X_base_laser = {0.3, 0.1, 0.4};
  const TrackingSimSummary s = write_tracking_sim(c, dir_);
  const auto odom = rows(s.folder / "odom.csv");
  const auto gt = gt_rows(s.folder);
  ASSERT_GT(gt.size(), 60u);
  for (const GtRow& g : gt) {
    const auto& o = odom.at(g.scan * 10);  // 100 Hz odometry, 10 Hz scans
    ASSERT_DOUBLE_EQ(std::stod(o.at(0)), g.t);
    const Pose2 X_odom_base{std::stod(o.at(2)), std::stod(o.at(3)), std::stod(o.at(4))};
    const Eigen::Vector2d p = X_odom_base.compose(c.laser.X_base_laser).transform({g.x, g.y});
    EXPECT_NEAR(p.x(), 4.0, 1e-5) << "scan " << g.scan;
    EXPECT_NEAR(p.y(), 2.0, 1e-5) << "scan " << g.scan;
  }
  // 0.5 m/s after the wheels' 0.3 s acceleration (20 rad/s² up to 6.25 rad/s): about 8 cm behind.
  EXPECT_NEAR(std::stod(odom.back().at(2)), 0.5 * 7.99 - 0.08, 0.02);
}

// A person 8 m ahead hidden behind one 3 m ahead is not annotated unless occluded
// people are asked for.
TEST_F(TrackingSimTest, OccludedPeopleAreAnnotatedOnlyOnRequest) {
  TrackingSimConfig c = config(write_trajectories({{1, {{0.0, 0.0, 3.2}, {8.0, 0.0, 3.2}}},
                                                   {2, {{0.0, 0.0, 8.2}, {8.0, 0.0, 8.2}}}}));
  c.robot_start = {0.0, 0.0, 0.5 * std::numbers::pi};
  TrackingSimSummary s = write_tracking_sim(c, dir_);
  EXPECT_EQ(s.max_in_view, 1);
  for (const GtRow& g : gt_rows(s.folder)) EXPECT_EQ(g.id, 1);
  c.include_occluded = true;
  c.name = "occluded";
  s = write_tracking_sim(c, dir_);
  EXPECT_EQ(s.min_in_view, 2);
  EXPECT_EQ(s.gt_rows, 2 * s.scans);
}

// The folder is usable as the tracker's input: scans + noisy wheel odometry +
// the laser mount, tracks moved into the laser frame land on the annotations.
TEST_F(TrackingSimTest, TheTrackerFindsTheAnnotatedPeople) {
  TrackingSimConfig c = config(write_trajectories({{1, {{0.0, 2.0, -3.0}, {8.0, 6.0, -1.0}}},
                                                   {2, {{0.0, 7.0, 3.0}, {8.0, 2.0, 2.0}}},
                                                   {3, {{0.0, -3.0, 4.0}, {8.0, 1.0, 5.0}}}}));
  c.laser.beams = 1081;
  c.laser.fov_deg = 270.0;
  c.laser.X_base_laser = {0.25, -0.05, 0.3};
  c.path = RobotPath::kCircle;
  c.circle_radius = 2.0;
  const TrackingSimSummary s = write_tracking_sim(c, dir_);
  const hal::laser::RecordedScans scans = hal::laser::load_recorded_scans(s.folder / "scans.csv");
  const auto odom = rows(s.folder / "odom.csv");
  std::vector<std::vector<GtRow>> gt(scans.size());
  for (const GtRow& g : gt_rows(s.folder)) gt[g.scan].push_back(g);

  estimation::people::PeopleTrackerConfig tc;
  tc.beams = 1081;
  tc.laser_x = 0.25;
  tc.laser_y = -0.05;
  tc.laser_yaw = 0.3;
  estimation::people::PeopleTracker tracker(tc);
  LaserScan scan;
  scan.angle_min = static_cast<float>(scans.angle_min);
  scan.angle_increment = static_cast<float>(scans.angle_increment);
  scan.range_min = static_cast<float>(scans.range_min);
  scan.range_max = static_cast<float>(scans.range_max);
  std::size_t matched = 0, annotated = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const auto r = scans.scan(k);
    scan.ranges.assign(r.begin(), r.end());
    const auto& o = odom.at(k * 10);
    const Pose2 X_odom_base{std::stod(o.at(2)), std::stod(o.at(3)), std::stod(o.at(4))};
    const auto tracks = tracker.update(scan, X_odom_base, from_seconds(scans.t_s[k]));
    ASSERT_EQ(tracker.last_reject(), estimation::people::ScanReject::kNone);
    if (k < 20) continue;  // confirmation
    const Pose2 X_odom_laser = X_odom_base.compose(c.laser.X_base_laser);
    for (const GtRow& g : gt[k]) {
      ++annotated;
      for (const auto& t : tracks) {
        if ((X_odom_laser.inverse_transform(t.p) - Eigen::Vector2d(g.x, g.y)).norm() < 0.3) {
          ++matched;
          break;
        }
      }
    }
  }
  ASSERT_GT(annotated, 60u);
  EXPECT_GT(static_cast<double>(matched), 0.8 * static_cast<double>(annotated)) << matched << " of " << annotated;
}

TEST_F(TrackingSimTest, TwoRunsAreByteIdentical) {
  const fs::path traj = write_trajectories({{1, {{0.0, 3.0, -2.0}, {8.0, 3.0, 2.0}}},
                                            {2, {{1.0, 6.0, 3.0}, {7.0, 1.0, 3.0}}},
                                            {3, {{0.0, -4.0, 0.0}, {8.0, 2.0, 1.0}}}});
  TrackingSimConfig c = config(traj);
  c.path = RobotPath::kCircle;
  c.gzip = true;
  c.copies = 2;
  c.copy_shift_s = 0.0;
  c.copy_stagger_s = 2.0;
  c.copy_rotation_rad = 1.0;
  write_tracking_sim(c, dir_ / "a");
  write_tracking_sim(c, dir_ / "b");
  for (const char* f : {"scans.csv.gz", "odom.csv", "people_gt.csv", "annotated_scans.csv", "scan_geometry.txt",
                        "frames.txt"}) {
    const std::string a = slurp(dir_ / "a" / "set" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, slurp(dir_ / "b" / "set" / f)) << f;
  }
  c.seed = 2;
  write_tracking_sim(c, dir_ / "c");
  EXPECT_NE(slurp(dir_ / "a" / "set" / "scans.csv.gz"), slurp(dir_ / "c" / "set" / "scans.csv.gz"));
}

TEST_F(TrackingSimTest, BadArgumentsGiveClearErrors) {
  const fs::path traj = write_trajectories({{1, {{0.0, 3.0, 0.0}, {8.0, 3.0, 1.0}}}});
  auto run = [&](std::vector<std::string> args) {
    args.push_back("--out");
    args.push_back((dir_ / "out").string());
    args.push_back("--quiet");
    ::testing::internal::CaptureStderr();
    const int rc = run_tracking_sim(args, dir_);
    return std::make_pair(rc, ::testing::internal::GetCapturedStderr());
  };
  auto [rc, err] = run({"--trajectories", (dir_ / "missing.csv").string()});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("missing.csv: no such file"), std::string::npos) << err;

  std::tie(rc, err) = run({"--trajectories", traj.string(), "--start", "100"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("window [100, 160] s of"), std::string::npos) << err;
  EXPECT_NE(err.find("has no samples (the file spans [0, 8] s)"), std::string::npos) << err;

  std::tie(rc, err) = run({"--trajectories", traj.string(), "--duration", "abc"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("--duration abc: must be a number"), std::string::npos) << err;

  std::tie(rc, err) = run({"--trajectories", traj.string(), "--copies", "3", "--copy-stagger", "30"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("copy_stagger_s"), std::string::npos) << err;

  std::tie(rc, err) = run({"--path", "zigzag"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("--path zigzag: must be standing, line or circle"), std::string::npos) << err;

  std::tie(rc, err) = run({"--only", "nowhere_standing"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("no such default data set"), std::string::npos) << err;

  std::tie(rc, err) = run({"--bogus"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("unknown option --bogus"), std::string::npos) << err;

  // A bad row names the file and line.
  const fs::path bad = dir_ / "bad.csv";
  std::ofstream(bad) << "t_s,id,x_m,y_m\n0,1,2,3\n0.4,1,x,3\n";
  std::tie(rc, err) = run({"--trajectories", bad.string()});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("bad.csv:3"), std::string::npos) << err;

  std::tie(rc, err) = run({"--trajectories", traj.string(), "--duration", "2"});
  EXPECT_EQ(rc, 0) << err;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "people_standing" / "scans.csv"));
}

}  // namespace
}  // namespace carenav::eval
