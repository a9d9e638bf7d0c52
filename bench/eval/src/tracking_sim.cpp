#include "carenav/eval/tracking_sim.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "carenav/core/diff_drive.hpp"
#include "carenav/estimation/localisation/wheel_odometry.hpp"
#include "carenav/hal/map/map_file.hpp"
#include "carenav/hal/sim/sim_world.hpp"
#include "carenav/hal/sim/trajectory_csv.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;
using hal::sim::PersonState;

constexpr const char* kLaserFrame = "laser";
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

/// v with `decimals` decimals, or as %g for decimals < 0.
std::string fmt(int decimals, double v) {
  char buf[64];
  if (decimals < 0) std::snprintf(buf, sizeof buf, "%g", v);
  else std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
/// Shortest text that reads back as the same double (like the real files' repr).
std::string exact(double v) {
  char buf[40];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// Plain or gzip text output; gzip with zlib's defaults (mtime 0 in the header),
/// so the bytes depend only on the text.
class TextOut {
 public:
  TextOut(const fs::path& file, bool gzip) : file_(file), gzip_(gzip) {
    if (gzip_) gz_ = gzopen(file.c_str(), "wb6");
    else os_.open(file, std::ios::binary);
    if (gzip_ ? gz_ == nullptr : !os_) throw std::runtime_error("cannot write " + file.string());
  }
  ~TextOut() {
    if (gz_ != nullptr) gzclose(gz_);
  }
  TextOut(const TextOut&) = delete;
  TextOut& operator=(const TextOut&) = delete;
  void write(const std::string& s) {
    if (s.empty()) return;
    if (gzip_) ok_ = ok_ && gzwrite(gz_, s.data(), static_cast<unsigned>(s.size())) == static_cast<int>(s.size());
    else ok_ = ok_ && static_cast<bool>(os_.write(s.data(), static_cast<std::streamsize>(s.size())));
  }
  void close() {
    bool closed = true;
    if (gz_ != nullptr) {
      closed = gzclose(gz_) == Z_OK;
      gz_ = nullptr;
    } else if (!gzip_) {
      os_.close();
      closed = !os_.fail();
    }
    if (!ok_ || !closed) throw std::runtime_error("cannot write " + file_.string());
  }

 private:
  fs::path file_;
  bool gzip_;
  gzFile gz_ = nullptr;
  std::ofstream os_;
  bool ok_ = true;
};

Eigen::Vector2d rotate(double a, const Eigen::Vector2d& p) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}

/// The file's samples within [t0, t1] (file time), for the centre and the window check.
struct WindowStats {
  std::size_t samples = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double file_t_min = std::numeric_limits<double>::infinity(), file_t_max = -std::numeric_limits<double>::infinity();
};
WindowStats window_stats(const std::vector<hal::sim::Trajectory>& tracks, double t0, double t1) {
  WindowStats w;
  for (const auto& tr : tracks) {
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      w.file_t_min = std::min(w.file_t_min, tr.t[i]);
      w.file_t_max = std::max(w.file_t_max, tr.t[i]);
      if (tr.t[i] < t0 || tr.t[i] > t1) continue;
      ++w.samples;
      w.sum += tr.p[i];
    }
  }
  return w;
}

OccupancyGrid open_space() {
  // Outside the grid nothing is solid (GridRaycaster), so a few free cells are an open space.
  OccupancyGrid g;
  g.geometry = {1.0, -2.0, -2.0, 4, 4};
  g.cells.assign(g.geometry.size(), kCellFree);
  return g;
}

std::string header_source(const TrackingSimConfig& c) {
  return "# source: carenav-eval tracking-sim, data set " + c.name + ", trajectories " +
         c.trajectories.filename().string() + ", seed " + std::to_string(c.seed) +
         " (simulated: hal/sim replayed tracks, two legs per person, LaserModel)\n";
}

std::string geometry_lines(const TrackingSimConfig& c, const LaserScan& proto, const char* prefix) {
  const double amin = static_cast<double>(proto.angle_min), inc = static_cast<double>(proto.angle_increment);
  const double amax = proto.angle(proto.ranges.size() - 1);
  std::string s;
  auto kv = [&](const std::string& k, const std::string& v) { s += prefix + k + ": " + v + "\n"; };
  kv("topic", "/scan");
  kv("frame_id", kLaserFrame);
  kv("num_ranges", std::to_string(proto.ranges.size()));
  kv("angle_min", exact(amin));
  kv("angle_max", exact(amax));
  kv("angle_increment", exact(inc));
  kv("time_increment", "0");  // the simulated laser casts every beam at the scan's instant
  kv("scan_time", exact(1.0 / c.scan_rate_hz));
  kv("range_min", exact(static_cast<double>(proto.range_min)));
  kv("range_max", exact(static_cast<double>(proto.range_max)));
  kv("angle_min_deg", fmt(6, amin * kDegPerRad));
  kv("angle_max_deg", fmt(6, amax * kDegPerRad));
  kv("angle_increment_deg", exact(inc * kDegPerRad));
  return s;
}

void append_range(std::string& row, float r) {
  if (std::isnan(r)) row += ",nan";
  else if (std::isinf(r)) row += r > 0 ? ",inf" : ",-inf";
  else {
    char buf[24];
    std::snprintf(buf, sizeof buf, ",%.3f", static_cast<double>(r));
    row += buf;
  }
}

const char* to_string(RobotPath p) {
  switch (p) {
    case RobotPath::kStanding: return "standing";
    case RobotPath::kLine: return "line";
    case RobotPath::kCircle: return "circle";
  }
  return "?";
}

}  // namespace

void TrackingSimConfig::validate(Validator& v) const {
  v.check(!name.empty() && name.find('/') == std::string::npos && name != "." && name != "..", "name", name,
          "must be a plain folder name");
  v.check(!trajectories.empty(), "trajectories", "\"\"", "must name a t_s,id,x_m,y_m CSV file");
  v.check(std::isfinite(start_s), "start_s", start_s, "must be finite (s)");
  v.check(duration_s > 0.0 && duration_s <= 1e5, "duration_s", duration_s, "must be in (0, 1e5] s");
  v.check(copies >= 1 && copies <= 64, "copies", copies, "must be in [1, 64]");
  v.check(std::isfinite(copy_shift_s), "copy_shift_s", copy_shift_s, "must be finite (s)");
  v.check(copy_stagger_s >= 0.0 && copy_stagger_s * (copies - 1) < duration_s, "copy_stagger_s", copy_stagger_s,
          "must be >= 0 with (copies - 1) * copy_stagger_s < duration_s (every copy enters)");
  v.check(std::isfinite(copy_rotation_rad), "copy_rotation_rad", copy_rotation_rad, "must be finite (rad)");
  v.check(std::isfinite(rotation_rad), "rotation_rad", rotation_rad, "must be finite (rad)");
  v.check(centre.allFinite(), "centre", std::to_string(centre.x()) + ", " + std::to_string(centre.y()),
          "must be finite (m)");
  v.check(std::isfinite(robot_start.x) && std::isfinite(robot_start.y) && std::isfinite(robot_start.yaw),
          "robot_start", std::to_string(robot_start.x) + ", " + std::to_string(robot_start.y), "must be finite");
  v.check(speed > 0.0 && speed <= 2.0, "speed", speed, "must be in (0, 2] m/s");
  v.check(circle_radius >= 0.5 && circle_radius <= 100.0, "circle_radius", circle_radius, "must be in [0.5, 100] m");
  v.check(odom_rate_hz >= 1.0 && odom_rate_hz <= 1000.0, "odom_rate_hz", odom_rate_hz, "must be in [1, 1000] Hz");
  const double ratio = odom_rate_hz / scan_rate_hz;
  v.check(scan_rate_hz > 0.0 && scan_rate_hz <= odom_rate_hz && std::abs(ratio - std::round(ratio)) < 1e-9,
          "scan_rate_hz", scan_rate_hz, "must divide odom_rate_hz (" + std::to_string(odom_rate_hz) + " Hz) evenly");
  v.check(min_visible_beams >= 1 && min_visible_beams <= 1000, "min_visible_beams", min_visible_beams,
          "must be in [1, 1000]");
  v.nested("laser", laser);
  v.nested("body", body);
}

std::vector<PersonInView> people_in_view(const Pose2& X_map_laser, std::span<const PersonState> people,
                                         const hal::sim::PersonBodyConfig& body,
                                         const hal::sim::LaserModelConfig& laser, std::span<const double> scan_angles,
                                         std::span<const float> true_ranges) {
  std::vector<PersonInView> out;
  const double half_fov = 0.5 * laser.fov_deg / kDegPerRad;
  const double r = body.leg_radius;
  const std::size_t n = scan_angles.size();
  const double amin = n > 0 ? scan_angles[0] : 0.0;
  const double inc = n > 1 ? scan_angles[1] - scan_angles[0] : 0.0;
  for (const PersonState& p : people) {
    if (!p.active) continue;
    PersonInView v;
    v.id = p.id;
    v.p_laser = X_map_laser.inverse_transform(p.p_map);
    const double bearing = std::atan2(v.p_laser.y(), v.p_laser.x());
    v.in_range_fov = v.p_laser.norm() <= laser.range_max && (laser.fov_deg >= 360.0 || std::abs(bearing) <= half_fov);
    // A beam sees this person when its noise-free first return is where the beam
    // enters one of the legs (the same ray–disc hit as the laser model's).
    for (const Eigen::Vector2d* leg : {&p.left_leg, &p.right_leg}) {
      const Eigen::Vector2d q = X_map_laser.inverse_transform(*leg);
      const double rho = q.norm();
      if (rho <= r || n == 0) continue;
      const double a = std::atan2(q.y(), q.x()), half = std::asin(std::min(1.0, r / rho)) + std::abs(inc);
      long lo = 0, hi = static_cast<long>(n) - 1;
      if (inc > 0.0) {
        lo = std::max(lo, static_cast<long>(std::floor((a - half - amin) / inc)));
        hi = std::min(hi, static_cast<long>(std::ceil((a + half - amin) / inc)));
      }
      for (long i = lo; i <= hi; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const double cx = std::cos(scan_angles[k]), sy = std::sin(scan_angles[k]);
        const double b = cx * q.x() + sy * q.y(), disc = b * b - (rho * rho - r * r);
        if (b <= 0.0 || disc < 0.0) continue;
        const double t = b - std::sqrt(disc);
        if (std::abs(static_cast<double>(true_ranges[k]) - t) <= 1e-4 * std::max(1.0, t)) ++v.beams_hit;
      }
    }
    if (v.in_range_fov) out.push_back(v);
  }
  return out;
}

TrackingSimSummary write_tracking_sim(const TrackingSimConfig& cfg, const fs::path& out_dir) {
  {
    Validator v("tracking-sim " + cfg.name);
    cfg.validate(v);
    throw_if_invalid(v, "TrackingSimConfig");
  }
  if (!fs::is_regular_file(cfg.trajectories)) {
    throw ConfigError("tracking-sim " + cfg.name + ": trajectories = " + cfg.trajectories.string() +
                      ": no such file (a t_s,id,x_m,y_m CSV, e.g. ../shared/data/pedestrians/biwi_eth.csv)");
  }
  const std::vector<hal::sim::Trajectory> tracks = hal::sim::load_trajectory_csv(cfg.trajectories);
  const WindowStats w0 = window_stats(tracks, cfg.start_s, cfg.start_s + cfg.duration_s);
  if (w0.samples == 0) {
    throw ConfigError("tracking-sim " + cfg.name + ": window [" + fmt(-1, cfg.start_s) + ", " +
                      fmt(-1, cfg.start_s + cfg.duration_s) + "] s of " + cfg.trajectories.string() +
                      " has no samples (the file spans [" + fmt(-1, w0.file_t_min) + ", " + fmt(-1, w0.file_t_max) +
                      "] s); choose start_s and duration_s inside it");
  }
  const Eigen::Vector2d centre =
      cfg.auto_centre ? Eigen::Vector2d(w0.sum / static_cast<double>(w0.samples)) : cfg.centre;

  hal::sim::WorldConfig wc;
  wc.laser = cfg.laser;
  wc.body = cfg.body;
  wc.max_people = 100000;
  for (int k = 0; k < cfg.copies; ++k) {
    hal::sim::ReplayConfig r;
    r.file = cfg.trajectories;
    r.rotation_rad = cfg.rotation_rad + k * cfg.copy_rotation_rad;
    r.translation = -rotate(r.rotation_rad, centre);
    r.time_start_s = cfg.start_s + k * cfg.copy_shift_s;
    r.time_offset_s = k * cfg.copy_stagger_s;
    r.window_s = cfg.duration_s - r.time_offset_s;
    if (window_stats(tracks, r.time_start_s, r.time_start_s + r.window_s).samples == 0) {
      throw ConfigError("tracking-sim " + cfg.name + ": copy " + std::to_string(k) + " replays file time [" +
                        fmt(-1, r.time_start_s) + ", " + fmt(-1, r.time_start_s + r.window_s) + "] s of " +
                        cfg.trajectories.string() + ", which has no samples (the file spans [" +
                        fmt(-1, w0.file_t_min) + ", " + fmt(-1, w0.file_t_max) +
                        "] s); lower copies or copy_shift_s");
    }
    wc.replays.push_back(r);
  }
  OccupancyGrid map = cfg.map.empty() ? open_space() : hal::load_map_server(cfg.map);

  Pose2 start = cfg.robot_start;
  Twist2 cmd{};
  if (cfg.path == RobotPath::kLine) cmd = {cfg.speed, 0.0};
  if (cfg.path == RobotPath::kCircle) {
    start = {cfg.circle_radius, 0.0, 0.5 * std::numbers::pi};
    cmd = {cfg.speed, cfg.speed / cfg.circle_radius};
  }
  hal::sim::SimWorld world(map, wc, start, cfg.seed);
  world.set_wheel_command(twist_to_wheels(cmd, wc.robot.wheels));

  // The noise-free twin of the laser: which beam hits which leg first.
  hal::sim::LaserModelConfig clean = cfg.laser;
  clean.noise_sigma = 0.0;
  clean.dropout_probability = 0.0;
  hal::sim::LaserModel truth_laser(clean, cfg.body, map);
  hal::sim::ZigguratNormal normal;
  Rng unused_rng(0);
  LaserScan scan = world.make_scan_prototype(), clean_scan = truth_laser.make_scan_prototype();
  std::vector<double> angles(scan.ranges.size());
  for (std::size_t i = 0; i < angles.size(); ++i) angles[i] = scan.angle(i);
  std::vector<float> true_ranges(scan.ranges.size());

  estimation::WheelOdometryConfig oc;
  oc.wheels = wc.robot.wheels;
  estimation::WheelOdometry odometry(oc);

  const fs::path folder = out_dir / cfg.name;
  fs::create_directories(folder);
  TextOut scans_out(folder / (cfg.gzip ? "scans.csv.gz" : "scans.csv"), cfg.gzip);
  TextOut odom_out(folder / "odom.csv", false);
  TextOut gt_out(folder / "people_gt.csv", false);
  TextOut ann_out(folder / "annotated_scans.csv", false);

  const TimeNs dt = hz_to_period(cfg.odom_rate_hz);
  const long steps = std::lround(cfg.duration_s * cfg.odom_rate_hz);
  const long scan_every = std::lround(cfg.odom_rate_hz / cfg.scan_rate_hz);

  std::string head = "# 2-D laser scans, " + cfg.name + "\n" + header_source(cfg) + geometry_lines(cfg, scan, "# ");
  head += "# t_s = stamp_s = simulated time (s from the start); r_i in metres; nan (dropout or below range_min) "
          "and inf (no return within range_max) are invalid returns\nt_s,stamp_s";
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) head += ",r" + std::to_string(i);
  scans_out.write(head + "\n");
  odom_out.write("# wheel odometry, " + cfg.name + "\n" + header_source(cfg) + "# frame odom -> child base_link; " +
                 (cfg.odom == OdomSource::kEncoders
                      ? "dead reckoning (estimation::WheelOdometry) of the simulator's wheel encoders, which carry "
                        "slip noise (relative sigma " + exact(wc.robot.encoder_noise) + " per reading)"
                      : "exact: the simulator's true base pose relative to its start pose") +
                 "; odom = the base's start pose; x,y m, yaw rad, vx m/s and wz rad/s in the child frame\n"
                 "# t_s = stamp_s = simulated time (s)\nt_s,stamp_s,x,y,yaw,vx,wz\n");
  gt_out.write("# ground-truth people positions (simulated), " + cfg.name + "\n" + header_source(cfg) +
               "# t_s = time of the annotated scan; scan_index = 0-based data row of that scan in scans.csv;\n"
               "# x,y metres in frame \"frame\" (the laser frame at that scan), body centre; "
               "id = simulator person id;\n" +
               (cfg.include_occluded ? "# every person whose centre is within range_max and the field of view, "
                                       "visible or occluded\n"
                                     : "# a person is listed when its centre is within range_max and the field of view "
                                       "and at least " + std::to_string(cfg.min_visible_beams) +
                                           " beams' noise-free first return is on one of its legs\n") +
               "t_s,id,x,y,frame,scan_index\n");
  ann_out.write("# annotated scans of " + cfg.name + ": every scan (0-based data rows of scans.csv), including those "
                "with nobody in view\nscan_index\n");

  TrackingSimSummary sum;
  sum.folder = folder;
  sum.people_replayed = world.people().size();
  sum.min_in_view = std::numeric_limits<int>::max();
  sum.histogram.assign(9, 0);
  double in_view_total = 0.0;
  const Pose2 X_start_inv = start.inverse();
  std::string row;
  for (long step = 0; step < steps; ++step) {
    if (step > 0) world.step(dt);
    const double t = to_seconds(world.now());
    const std::string ts = fmt(6, t);
    Pose2 X_odom_base;
    Twist2 twist;
    if (cfg.odom == OdomSource::kEncoders) {
      (void)odometry.update(world.wheel_state());  // the first sample initialises; none is rejected here
      X_odom_base = odometry.X_odom_base();
      twist = odometry.velocity();
    } else {
      X_odom_base = X_start_inv.compose(world.robot_pose());
      twist = world.robot_twist();
    }
    odom_out.write(ts + "," + ts + "," + fmt(9, X_odom_base.x) + "," + fmt(9, X_odom_base.y) + "," +
                   fmt(9, X_odom_base.yaw) + "," + fmt(9, twist.v) + "," + fmt(9, twist.w) + "\n");
    if (step % scan_every != 0) continue;

    const std::size_t index = sum.scans++;
    world.scan(scan);
    const std::span<const PersonState> people = world.people();
    const Pose2 X_map_laser = world.robot_pose().compose(cfg.laser.X_base_laser);
    truth_laser.scan(world.robot_pose(), people, unused_rng, normal, clean_scan);
    for (std::size_t i = 0; i < true_ranges.size(); ++i) true_ranges[i] = truth_laser.true_range(i);
    row = ts + "," + ts;
    for (const float r : scan.ranges) append_range(row, r);
    scans_out.write(row + "\n");
    ann_out.write(std::to_string(index) + "\n");
    int in_view = 0;
    for (const PersonInView& p : people_in_view(X_map_laser, people, cfg.body, cfg.laser, angles, true_ranges)) {
      if (!cfg.include_occluded && p.beams_hit < cfg.min_visible_beams) continue;
      ++in_view;
      gt_out.write(ts + "," + std::to_string(p.id) + "," + fmt(6, p.p_laser.x()) + "," + fmt(6, p.p_laser.y()) +
                   "," + kLaserFrame + "," + std::to_string(index) + "\n");
    }
    sum.gt_rows += static_cast<std::size_t>(in_view);
    sum.min_in_view = std::min(sum.min_in_view, in_view);
    sum.max_in_view = std::max(sum.max_in_view, in_view);
    in_view_total += in_view;
    ++sum.histogram[static_cast<std::size_t>(std::min(in_view / 5, 8))];
  }
  scans_out.close();
  odom_out.close();
  gt_out.close();
  ann_out.close();
  sum.contacts = world.collision_count();
  sum.mean_in_view = sum.scans > 0 ? in_view_total / static_cast<double>(sum.scans) : 0.0;
  if (sum.scans == 0) sum.min_in_view = 0;

  TextOut geo(folder / "scan_geometry.txt", false);
  geo.write("# LaserScan geometry, constant for all " + std::to_string(sum.scans) + " scans of /scan\n" +
            header_source(cfg) + geometry_lines(cfg, scan, "") +
            "# beam i points at angle_min + i * angle_increment (radians, counter-clockwise, x forward) in frame_id\n"
            "# values are the simulated scan's float32 geometry widened to double\n");
  geo.close();

  const Pose2& L = cfg.laser.X_base_laser;
  const double qz = std::sin(0.5 * L.yaw), qw = std::cos(0.5 * L.yaw);
  TextOut frames(folder / "frames.txt", false);
  frames.write("# coordinate frames of " + cfg.name + "\n" + header_source(cfg) +
               "# scans (/scan) are in frame: " + kLaserFrame + "\n"
               "# static transforms (constant over the run); child pose in parent frame:\n"
               "# x y z in metres; qx qy qz qw quaternion; roll pitch yaw in radians (yaw about z, counter-clockwise)\n"
               "parent child x y z qx qy qz qw roll pitch yaw\n"
               "base_link " + kLaserFrame + " " + exact(L.x) + " " + exact(L.y) + " 0 0 0 " + exact(qz) + " " +
               exact(qw) + " 0 0 " + exact(L.yaw) + "\n"
               "# base_link -> " + kLaserFrame + ": x " + exact(L.x) + ", y " + exact(L.y) + ", z 0, yaw " +
               exact(L.yaw) +
               " rad (" + fmt(1, L.yaw * kDegPerRad) + "\u00b0)\n"
               "# time-varying transforms (not listed above):\n"
               "#   odom -> base_link : odom.csv (robot " + to_string(cfg.path) + ")\n"
               "# ground-truth people (people_gt.csv) are in frame: " + kLaserFrame + "\n");
  frames.close();
  return sum;
}

}  // namespace carenav::eval
