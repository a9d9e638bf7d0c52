// `carenav-eval tracking-sim`: the default data sets and the command line.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>

#include "carenav/eval/cli_parse.hpp"
#include "carenav/eval/tracking_sim.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;
constexpr double kRadPerDeg = std::numbers::pi / 180.0;

/// One preset: 90 s of a file, overlaid copies ramping the crowd up over the run.
TrackingSimConfig preset(const fs::path& dir, const std::string& file, int copies, double shift, double stagger,
                         bool moving) {
  TrackingSimConfig c;
  c.name = file + (moving ? "_moving" : "_standing");
  c.trajectories = dir / (file + ".csv");
  c.start_s = 0.0;
  c.duration_s = 90.0;
  c.copies = copies;
  c.copy_shift_s = shift;
  c.copy_stagger_s = stagger;
  c.copy_rotation_rad = 0.5 * std::numbers::pi;  // copies cross each other's lanes at right angles
  c.path = moving ? RobotPath::kCircle : RobotPath::kStanding;
  c.circle_radius = 3.0;
  c.speed = 0.5;
  return c;
}

}  // namespace

std::vector<TrackingSimConfig> tracking_sim_presets(const fs::path& pedestrians_dir) {
  std::vector<TrackingSimConfig> out;
  for (const bool moving : {false, true}) {
    // The files have 6 people at a time on average (at most 27, 18, 20), and
    // occlusion hides part of them: 14 copies (10 for the denser zara01) take the
    // annotated count from about 5 to about 40. The copies' stretches overlap in
    // file time (shift < 90 s), so a person may come back later, rotated by 90°.
    out.push_back(preset(pedestrians_dir, "biwi_eth", 14, 50.0, 6.0, moving));
    out.push_back(preset(pedestrians_dir, "biwi_hotel", 14, 45.0, 6.0, moving));
    out.push_back(preset(pedestrians_dir, "crowds_zara01", 10, 30.0, 8.0, moving));
  }
  return out;
}

std::string tracking_sim_usage() {
  return "usage: carenav-eval tracking-sim [options]\n"
         "Simulates laser data sets with truth from ETH/UCY trajectories (hal/sim: replayed people with two\n"
         "swinging legs, the laser model's ray casting, noise and dropouts) and writes one folder per data set\n"
         "in the recording format (scan_geometry.txt, scans.csv[.gz], odom.csv, frames.txt, people_gt.csv,\n"
         "annotated_scans.csv). Without --trajectories: the six defaults (biwi_eth, biwi_hotel, crowds_zara01\n"
         "x standing, moving on a 3 m circle at 0.5 m/s), each 90 s with 14 (zara01: 10) overlaid copies of the\n"
         "file entering every 6 (8) s and rotated by 90 degrees each, so 5 to 40 people are in view.\n"
         "  --out DIR              output folder (default out/tracking-sim); data sets in DIR/<name>/\n"
         "  --data DIR             shared data folder holding pedestrians/\n"
         "                         (default $CARENAV_DATA_DIR, else ../shared/data)\n"
         "  --only a,b             default data sets to write, by name (e.g. biwi_eth_standing)\n"
         "  --trajectories FILE    one custom data set from this t_s,id,x_m,y_m CSV instead of the defaults\n"
         "  --name NAME            its folder name (default <file stem>_<path>)\n"
         "  --start S --duration S file time at sim time 0, and seconds simulated (default 0, 60)\n"
         "  --copies K --copy-shift S --copy-stagger S --copy-rotation-deg A\n"
         "                         overlaid copies: copy k replays file time start + k*shift, enters at k*stagger s,\n"
         "                         rotated by k*A about the scene centre (default 1, 60, 0, 0)\n"
         "  --rotation-deg A       scene rotation about the centre (the mean position in the window)\n"
         "  --path P               standing | line | circle (default standing; circle about the scene centre)\n"
         "  --robot X,Y,YAW_DEG    standing and line start pose in the scene frame (default 0,0,0)\n"
         "  --speed V --radius R   line and circle speed (default 0.5 m/s) and circle radius (default 3 m)\n"
         "  --odom SRC             encoders (wheel odometry of the simulator's noisy encoders, default) | exact\n"
         "  --map YAML             a map_server map in the scene frame (default: open space)\n"
         "  --scan-rate HZ --odom-rate HZ  scans written (default 10) and simulation/odometry rate (default 100)\n"
         "  --beams N --fov-deg A --range-max M --noise M --dropout P   laser (default 1081, 270, 30, 0.01, 0.002)\n"
         "  --min-beams N          beams on a person's legs for it to be annotated (default 3)\n"
         "  --include-occluded     annotate everyone in range and field of view, visible or not\n"
         "  --gzip                 write scans.csv.gz\n"
         "  --seed S               simulator seed (default 1); same options and seed => byte-identical files\n"
         "  --quiet                no summary lines\n"
         "  --help                 this text\n"
         "Exit status: 0 written, 2 usage or configuration error (bad option, missing file, empty window),\n"
         "1 other failure.\n";
}

int run_tracking_sim(const std::vector<std::string>& args, const fs::path& data_dir) {
  fs::path out = "out/tracking-sim", data = data_dir, trajectories;
  std::vector<std::string> only;
  std::string name, error;
  bool quiet = false, help = false;
  std::vector<std::function<void(TrackingSimConfig&)>> overrides;
  for (std::size_t i = 0; i < args.size() && error.empty(); ++i) {
    const std::string& a = args[i];
    std::string v;
    auto value = [&]() {
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) {
        error = a + ": needs a value";
        return false;
      }
      v = args[++i];
      return true;
    };
    auto number = [&](double lo, double hi, std::function<void(TrackingSimConfig&, double)> set) {
      double x = 0.0;
      if (!value()) return;
      if (!parse_number(v, x) || x < lo || x > hi) {
        error = a + " " + v + ": must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        return;
      }
      overrides.push_back([x, set](TrackingSimConfig& c) { set(c, x); });
    };
    auto integer = [&](long lo, long hi, std::function<void(TrackingSimConfig&, long)> set) {
      long x = 0;
      if (!value()) return;
      if (!parse_number(v, x) || x < lo || x > hi) {
        error = a + " " + v + ": must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        return;
      }
      overrides.push_back([x, set](TrackingSimConfig& c) { set(c, x); });
    };
    if (a == "--help" || a == "-h") help = true;
    else if (a == "--quiet") quiet = true;
    else if (a == "--out") { if (value()) out = v; }
    else if (a == "--data") { if (value()) data = v; }
    else if (a == "--only") { if (value()) only = split_commas(v); }
    else if (a == "--trajectories") { if (value()) trajectories = v; }
    else if (a == "--name") { if (value()) name = v; }
    else if (a == "--start") number(-1e9, 1e9, [](auto& c, double x) { c.start_s = x; });
    else if (a == "--duration") number(1e-3, 1e5, [](auto& c, double x) { c.duration_s = x; });
    else if (a == "--copies") integer(1, 64, [](auto& c, long x) { c.copies = static_cast<int>(x); });
    else if (a == "--copy-shift") number(-1e9, 1e9, [](auto& c, double x) { c.copy_shift_s = x; });
    else if (a == "--copy-stagger") number(0.0, 1e5, [](auto& c, double x) { c.copy_stagger_s = x; });
    else if (a == "--copy-rotation-deg")
      number(-3600, 3600, [](auto& c, double x) { c.copy_rotation_rad = x * kRadPerDeg; });
    else if (a == "--rotation-deg") number(-3600, 3600, [](auto& c, double x) { c.rotation_rad = x * kRadPerDeg; });
    else if (a == "--speed") number(0.01, 2.0, [](auto& c, double x) { c.speed = x; });
    else if (a == "--radius") number(0.5, 100.0, [](auto& c, double x) { c.circle_radius = x; });
    else if (a == "--scan-rate") number(0.1, 1000.0, [](auto& c, double x) { c.scan_rate_hz = x; });
    else if (a == "--odom-rate") number(1.0, 1000.0, [](auto& c, double x) { c.odom_rate_hz = x; });
    else if (a == "--beams") integer(2, 100000, [](auto& c, long x) { c.laser.beams = static_cast<int>(x); });
    else if (a == "--fov-deg") number(1.0, 360.0, [](auto& c, double x) { c.laser.fov_deg = x; });
    else if (a == "--range-max") number(0.5, 1000.0, [](auto& c, double x) { c.laser.range_max = x; });
    else if (a == "--noise") number(0.0, 1.0, [](auto& c, double x) { c.laser.noise_sigma = x; });
    else if (a == "--dropout") number(0.0, 1.0, [](auto& c, double x) { c.laser.dropout_probability = x; });
    else if (a == "--min-beams") integer(1, 1000, [](auto& c, long x) { c.min_visible_beams = static_cast<int>(x); });
    else if (a == "--seed")
      integer(0, std::numeric_limits<long>::max(), [](auto& c, long x) { c.seed = static_cast<std::uint64_t>(x); });
    else if (a == "--include-occluded") overrides.push_back([](TrackingSimConfig& c) { c.include_occluded = true; });
    else if (a == "--gzip") overrides.push_back([](TrackingSimConfig& c) { c.gzip = true; });
    else if (a == "--map") {
      if (value()) overrides.push_back([m = fs::path(v)](TrackingSimConfig& c) { c.map = m; });
    } else if (a == "--path") {
      if (!value()) break;
      RobotPath p = RobotPath::kStanding;
      if (v == "standing") p = RobotPath::kStanding;
      else if (v == "line") p = RobotPath::kLine;
      else if (v == "circle") p = RobotPath::kCircle;
      else { error = "--path " + v + ": must be standing, line or circle"; break; }
      overrides.push_back([p](TrackingSimConfig& c) { c.path = p; });
    } else if (a == "--odom") {
      if (!value()) break;
      if (v != "encoders" && v != "exact") { error = "--odom " + v + ": must be encoders or exact"; break; }
      const OdomSource s = v == "exact" ? OdomSource::kExact : OdomSource::kEncoders;
      overrides.push_back([s](TrackingSimConfig& c) { c.odom = s; });
    } else if (a == "--robot") {
      if (!value()) break;
      const auto parts = split_commas(v);
      double x = 0, y = 0, yaw = 0;
      if (parts.size() != 3 || !parse_number(parts[0], x) || !parse_number(parts[1], y) ||
          !parse_number(parts[2], yaw)) {
        error = "--robot " + v + ": must be X,Y,YAW_DEG";
        break;
      }
      overrides.push_back([=](TrackingSimConfig& c) { c.robot_start = {x, y, yaw * kRadPerDeg}; });
    } else error = "unknown option " + a;
  }
  if (error.empty() && !trajectories.empty() && !only.empty())
    error = "--only selects default data sets; it cannot go with --trajectories";
  if (!error.empty()) {
    std::cerr << "carenav-eval tracking-sim: " << error << "\n\n" << tracking_sim_usage();
    return 2;
  }
  if (help) {
    std::cout << tracking_sim_usage();
    return 0;
  }
  std::vector<TrackingSimConfig> sets;
  if (!trajectories.empty()) {
    TrackingSimConfig c;
    c.trajectories = trajectories;
    for (const auto& o : overrides) o(c);
    const char* path = c.path == RobotPath::kStanding ? "standing" : c.path == RobotPath::kLine ? "line" : "circle";
    c.name = name.empty() ? trajectories.stem().string() + "_" + path : name;
    sets.push_back(c);
  } else {
    if (!name.empty()) {
      std::cerr << "carenav-eval tracking-sim: --name needs --trajectories\n";
      return 2;
    }
    for (TrackingSimConfig& c : tracking_sim_presets(data / "pedestrians")) {
      if (!only.empty() && std::find(only.begin(), only.end(), c.name) == only.end()) continue;
      for (const auto& o : overrides) o(c);
      sets.push_back(c);
    }
    for (const std::string& n : only) {
      if (std::none_of(sets.begin(), sets.end(), [&](const auto& c) { return c.name == n; })) {
        std::cerr << "carenav-eval tracking-sim: --only " << n << ": no such default data set (see --help)\n";
        return 2;
      }
    }
  }
  for (const TrackingSimConfig& c : sets) {
    TrackingSimSummary s;
    try {
      s = write_tracking_sim(c, out);
    } catch (const ConfigError& e) {
      std::cerr << "carenav-eval tracking-sim: configuration error\n" << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "carenav-eval tracking-sim: failure: " << e.what() << "\n";
      return 1;
    }
    if (!quiet) {
      std::printf("%s: %zu scans, %zu people replayed, %zu annotations, in view per scan min %d mean %.1f max %d;"
                  " scans by people in view [0,5) [5,10) ... [40,inf):",
                  s.folder.string().c_str(), s.scans, s.people_replayed, s.gt_rows, s.min_in_view, s.mean_in_view,
                  s.max_in_view);
      for (const std::size_t h : s.histogram) std::printf(" %zu", h);
      std::printf("; %llu robot contacts with people or walls (replayed people do not avoid the robot)\n",
                  static_cast<unsigned long long>(s.contacts));
    }
  }
  return 0;
}

}  // namespace carenav::eval
