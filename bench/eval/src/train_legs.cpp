#include "carenav/eval/train_legs.hpp"

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "carenav/core/validation.hpp"
#include "carenav/eval/cli.hpp"
#include "carenav/eval/cli_parse.hpp"
#include "carenav/eval/tracking_dataset.hpp"
#include "carenav/estimation/people/leg_features.hpp"
#include "carenav/estimation/people/leg_forest.hpp"
#include "carenav/hal/sim/sim_world.hpp"
#include "carenav/hal/sim/trajectory_csv.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;
using estimation::people::CircleFit;
using estimation::people::kLegFeatureCount;
using estimation::people::LegDetector;
using estimation::people::LegDetectorConfig;
using estimation::people::LegFeatures;
using estimation::people::LegSegment;
using estimation::people::ScanPoints;

constexpr double kIncrement = 0.3515625 * std::numbers::pi / 180.0;  // both recordings' beam spacing

/// Segments the gate lets through to the classifier at run time.
bool gated(const LegDetectorConfig& c, const LegSegment& s) {
  return s.range_mean <= c.max_range && s.n >= static_cast<std::uint32_t>(c.classifier.min_points) &&
         s.width <= c.classifier.max_width;
}

/// A 20 m square room with furniture (boxes) and posts (table and chair legs).
OccupancyGrid room(std::mt19937_64& rng) {
  OccupancyGrid g;
  g.geometry = {0.05, -10.0, -10.0, 400, 400};
  g.cells.assign(g.geometry.size(), kCellFree);
  auto fill = [&](double x0, double y0, double x1, double y1) {
    for (int cy = 0; cy < g.geometry.height; ++cy)
      for (int cx = 0; cx < g.geometry.width; ++cx) {
        const double x = g.geometry.origin_x + (cx + 0.5) * g.geometry.resolution;
        const double y = g.geometry.origin_y + (cy + 0.5) * g.geometry.resolution;
        if (x >= x0 && x <= x1 && y >= y0 && y <= y1) g.cells[g.geometry.index(cx, cy)] = kCellOccupied;
      }
  };
  fill(-10, -10, 10, -9.9);
  fill(-10, 9.9, 10, 10);
  fill(-10, -10, -9.9, 10);
  fill(9.9, -10, 10, 10);
  std::uniform_real_distribution<double> pos(-8.5, 8.5), size(0.3, 1.5), post(0.04, 0.10);
  for (int k = 0; k < 24; ++k) {
    const bool is_post = k % 2 == 1;
    const double x = pos(rng), y = pos(rng);
    if (std::hypot(x, y) < 1.5) continue;  // keep the robot free
    const double w = is_post ? post(rng) : size(rng), h = is_post ? w : size(rng);
    fill(x, y, x + w, y + h);
  }
  return g;
}

struct Samples {
  std::vector<LegFeatures> pos, pos_real, neg_real, neg_sim;
  std::size_t ambiguous = 0, real_segments = 0, real_static = 0, real_moving = 0;
};

void simulate(const TrainLegsOptions& o, Samples& out) {
  const std::vector<std::string> files = {"biwi_eth", "biwi_hotel", "crowds_zara01"};
  const fs::path dir = o.data_dir / "pedestrians";
  LegDetectorConfig lc = o.legs;
  lc.classifier.model.clear();
  int run = 0;
  for (const std::string& name : files) {
    const fs::path file = dir / (name + ".csv");
    if (!fs::is_regular_file(file))
      throw ConfigError("train-legs: " + file.string() + ": no such file (ETH/UCY trajectories, --data)");
    const auto tracks = hal::sim::load_trajectory_csv(file);
    for (int v = 0; v < 4; ++v, ++run) {
      std::mt19937_64 rng(o.seed * std::uint64_t{1000003} + static_cast<std::uint64_t>(run));
      const double t0 = v * o.sim_seconds;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      std::size_t ns = 0;
      for (const auto& tr : tracks)
        for (std::size_t i = 0; i < tr.t.size(); ++i)
          if (tr.t[i] >= t0 && tr.t[i] <= t0 + o.sim_seconds) {
            sum += tr.p[i];
            ++ns;
          }
      if (ns == 0) continue;  // the file is shorter than this window
      hal::sim::WorldConfig wc;
      wc.laser.beams = 768;
      wc.laser.fov_deg = 767 * 0.3515625;
      wc.laser.range_max = 11.0;
      wc.laser.noise_sigma = 0.0;  // added below, with mixed pixels
      wc.laser.dropout_probability = 0.0;
      wc.body.leg_radius = 0.045 + 0.01 * v;
      wc.body.hip_half_width = 0.08 + 0.03 * (v % 2);
      wc.body.stride_length = 1.1 + 0.2 * (v % 3);
      wc.body.swing_amplitude = 0.15 + 0.05 * ((v + 1) % 2);
      wc.max_people = 100000;
      hal::sim::ReplayConfig r;
      r.file = file;
      r.rotation_rad = 0.5 * std::numbers::pi * v;
      const double c = std::cos(r.rotation_rad), s = std::sin(r.rotation_rad);
      const Eigen::Vector2d centre = sum / static_cast<double>(ns);
      r.translation = -Eigen::Vector2d(c * centre.x() - s * centre.y(), s * centre.x() + c * centre.y());
      r.time_start_s = t0;
      r.window_s = o.sim_seconds;
      wc.replays.push_back(r);
      const OccupancyGrid map = room(rng);
      hal::sim::SimWorld world(map, wc, Pose2{0.0, 0.0, 1.3 * v}, o.seed + static_cast<std::uint64_t>(run));
      LaserScan scan = world.make_scan_prototype();
      ScanPoints pts(scan.ranges.size());
      LegDetector det(lc, scan.ranges.size());
      const double sigma0 = std::array<double, 4>{0.01, 0.02, 0.03, 0.015}[static_cast<std::size_t>(v)];
      std::normal_distribution<double> normal(0.0, 1.0);
      std::uniform_real_distribution<double> uni(0.0, 1.0);
      const TimeNs dt = from_seconds(0.1);
      const long steps = std::lround(o.sim_seconds * 10.0);
      const double R = wc.body.leg_radius;
      for (long step = 1; step <= steps; ++step) {
        world.step(dt);
        if (step % 4 != 0) continue;  // 2.5 Hz: fewer near-duplicate scans
        world.scan(scan);
        auto& rr = scan.ranges;
        // Mixed pixels: a beam straddling a range jump returns a range in between.
        for (std::size_t i = 0; i + 1 < rr.size(); ++i) {
          const float a = rr[i], b = rr[i + 1];
          if (!std::isfinite(a) || !std::isfinite(b) || std::abs(a - b) < 0.15f) continue;
          if (uni(rng) >= 0.25) continue;
          const std::size_t j = uni(rng) < 0.5 ? i : i + 1;
          const double lo = std::min(a, b), hi = std::max(a, b);
          rr[j] = static_cast<float>(lo + (0.1 + 0.8 * uni(rng)) * (hi - lo));
          ++i;
        }
        for (float& x : rr) {
          const double n = normal(rng), u = uni(rng);  // drawn for every beam: the stream does not depend on the scene
          if (!std::isfinite(x)) continue;
          if (u < 0.005) {
            x = std::numeric_limits<float>::quiet_NaN();
            continue;
          }
          const double xd = static_cast<double>(x);
          x = static_cast<float>(xd + n * (sigma0 + 0.002 * xd));
        }
        const Pose2 X_map_laser = world.robot_pose().compose(wc.laser.X_base_laser);
        pts.fill(scan, X_map_laser);
        det.detect(pts);
        const auto people = world.people();
        const auto segs = det.segments();
        for (std::size_t k = 0; k < segs.size(); ++k) {
          if (!gated(lc, segs[k])) continue;
          std::size_t on = 0, near = 0, n = 0;
          for (std::uint32_t i = segs[k].first; i <= segs[k].last; ++i) {
            if (!pts[i].valid) continue;
            ++n;
            double dmin = std::numeric_limits<double>::infinity();
            const Eigen::Vector2d p(pts[i].fx, pts[i].fy);
            for (const auto& q : people) {
              if (!q.active) continue;
              dmin = std::min({dmin, (p - q.left_leg).norm() - R, (p - q.right_leg).norm() - R});
            }
            if (dmin <= 0.05) ++on;
            if (dmin <= 0.30) ++near;
          }
          LegFeatures f;
          CircleFit fit;
          if (n > 0 && on * 10 >= n * 7) {
            det.segment_features(pts, k, f, fit);
            out.pos.push_back(f);
          } else if (near == 0) {
            det.segment_features(pts, k, f, fit);
            out.neg_sim.push_back(f);
          } else {
            ++out.ambiguous;
          }
        }
      }
    }
  }
}

void real_negatives(const TrainLegsOptions& o, Samples& out) {
  const fs::path dir = o.negatives.empty() ? o.data_dir / "laser" / "demo_stationary_simple_environment" : o.negatives;
  if (!fs::is_directory(dir))
    throw ConfigError("train-legs: negatives = " + dir.string() + ": no such data set folder (a stationary laser)");
  const TrackingDataset d = load_tracking_dataset(dir);
  if (d.has_odom()) {
    // A moving laser breaks the static rule; the recording must be stationary.
    double travel = 0.0;
    for (std::size_t i = 1; i < d.odom.size(); ++i)
      travel += std::hypot(d.odom[i].X_odom_base.x - d.odom[i - 1].X_odom_base.x,
                           d.odom[i].X_odom_base.y - d.odom[i - 1].X_odom_base.y);
    if (travel > 0.2) throw ConfigError("train-legs: " + dir.string() + ": the laser moves (" + std::to_string(travel) + " m of odometry); negatives need a stationary one");
  }
  auto valid = [&](float r) {
    const double x = static_cast<double>(r);
    return std::isfinite(x) && x > d.range_min && x < d.range_max;
  };
  // Per beam: the median range over the recording, and how often the beam returns.
  std::vector<double> median(d.beams, std::numeric_limits<double>::quiet_NaN());
  std::vector<float> col;
  for (std::size_t b = 0; b < d.beams; ++b) {
    col.clear();
    for (std::size_t i = 0; i < d.size(); ++i)
      if (valid(d.scan(i)[b])) col.push_back(d.scan(i)[b]);
    if (col.size() * 2 < d.size()) continue;  // mostly no return: no stable median
    std::nth_element(col.begin(), col.begin() + static_cast<std::ptrdiff_t>(col.size() / 2), col.end());
    median[b] = col[col.size() / 2];
  }
  LegDetectorConfig lc = o.legs;
  lc.classifier.model.clear();
  LegDetector det(lc, d.beams);
  ScanPoints pts(d.beams);
  LaserScan scan;
  scan.angle_min = static_cast<float>(d.angle_min);
  scan.angle_increment = static_cast<float>(d.angle_increment);
  scan.range_min = static_cast<float>(d.range_min);
  scan.range_max = static_cast<float>(d.range_max);
  scan.ranges.resize(d.beams);
  for (std::size_t i = 0; i < d.size(); i += 3) {
    std::copy(d.scan(i), d.scan(i) + d.beams, scan.ranges.begin());
    pts.fill(scan, Pose2{});
    det.detect(pts);
    const auto segs = det.segments();
    for (std::size_t k = 0; k < segs.size(); ++k) {
      if (!gated(lc, segs[k])) continue;
      ++out.real_segments;
      std::size_t n = 0, still = 0, front = 0;
      for (std::uint32_t b = segs[k].first; b <= segs[k].last; ++b) {
        if (!pts[b].valid) continue;
        ++n;
        const double m = median[b];
        if (std::isfinite(m) && std::abs(pts[b].range - m) <= 0.05 + 0.01 * m) ++still;
        // In front of what this beam sees nearly always: something that came and went.
        if (std::isfinite(m) && pts[b].range < m - 0.3 - 0.02 * m) ++front;
      }
      LegFeatures f;
      CircleFit fit;
      if (n > 0 && still * 10 >= n * 9) {
        ++out.real_static;
        det.segment_features(pts, k, f, fit);
        out.neg_real.push_back(f);
      } else if (o.real_positives && n > 0 && front == n) {
        // The only things that move before a stationary laser are people: their legs.
        ++out.real_moving;
        det.segment_features(pts, k, f, fit);
        out.pos_real.push_back(f);
      }
    }
  }
}

cv::Ptr<cv::ml::RTrees> train(const TrainLegsOptions& o, const std::vector<LegFeatures>& x, const std::vector<int>& y) {
  cv::Mat samples(static_cast<int>(x.size()), static_cast<int>(kLegFeatureCount), CV_32F);
  cv::Mat responses(static_cast<int>(x.size()), 1, CV_32S);
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = 0; j < kLegFeatureCount; ++j) samples.at<float>(static_cast<int>(i), static_cast<int>(j)) = x[i][j];
    responses.at<int>(static_cast<int>(i)) = y[i];
  }
  auto rt = cv::ml::RTrees::create();
  rt->setMaxDepth(o.max_depth);
  rt->setMinSampleCount(o.min_samples);
  rt->setActiveVarCount(4);  // ~ sqrt(15)
  rt->setCalculateVarImportance(false);
  rt->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, o.trees, 0.0));
  cv::theRNG().state = o.seed;  // cv::ml draws its bootstrap samples from here
  rt->train(cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses));
  return rt;
}

}  // namespace

TrainLegsReport train_legs(const TrainLegsOptions& o) {
  {
    Validator v("train-legs");
    v.check(o.trees >= 1 && o.trees <= 1000, "trees", o.trees, "must be in [1, 1000]");
    v.check(o.max_depth >= 1 && o.max_depth <= 30, "depth", o.max_depth, "must be in [1, 30]");
    v.check(o.min_samples >= 1, "min_samples", o.min_samples, "must be >= 1");
    v.check(o.sim_seconds >= 1.0 && o.sim_seconds <= 3600.0, "sim_seconds", o.sim_seconds, "must be in [1, 3600] s");
    v.check(o.max_per_class >= 10, "max_per_class", o.max_per_class, "must be >= 10");
    v.check(o.holdout >= 0.0 && o.holdout < 0.9, "holdout", o.holdout, "must be in [0, 0.9)");
    v.check(!o.out.empty(), "out", "\"\"", "must name the model file");
    throw_if_invalid(v, "train-legs options");
  }
  Samples s;
  simulate(o, s);
  real_negatives(o, s);
  TrainLegsReport rep;
  rep.positives = s.pos.size();
  rep.positives_real = s.pos_real.size();
  rep.negatives_real = s.neg_real.size();
  rep.negatives_sim = s.neg_sim.size();
  rep.ambiguous = s.ambiguous;
  rep.real_segments = s.real_segments;
  rep.real_static = s.real_static;
  if (s.pos.size() < 10 || s.neg_real.size() + s.neg_sim.size() < 10)
    throw ConfigError("train-legs: too few samples (" + std::to_string(s.pos.size()) + " legs, " +
                      std::to_string(s.neg_real.size() + s.neg_sim.size()) + " others)");
  std::mt19937_64 rng(o.seed);
  auto keep = [&](std::vector<LegFeatures>& v, std::size_t n) {
    std::shuffle(v.begin(), v.end(), rng);
    if (v.size() > n) v.resize(n);
  };
  const auto cap = static_cast<std::size_t>(o.max_per_class);
  keep(s.pos_real, cap / 2);
  keep(s.pos, cap - s.pos_real.size());
  keep(s.neg_real, cap * 2 / 3);
  keep(s.neg_sim, cap - s.neg_real.size());
  std::vector<std::pair<LegFeatures, int>> all;
  for (const auto& f : s.pos) all.emplace_back(f, 1);
  for (const auto& f : s.pos_real) all.emplace_back(f, 1);
  for (const auto& f : s.neg_real) all.emplace_back(f, 0);
  for (const auto& f : s.neg_sim) all.emplace_back(f, 0);
  std::shuffle(all.begin(), all.end(), rng);
  const auto ntest = static_cast<std::size_t>(std::floor(o.holdout * static_cast<double>(all.size())));
  std::vector<LegFeatures> x;
  std::vector<int> y;
  auto split = [&](std::size_t from, std::size_t to) {
    x.clear();
    y.clear();
    for (std::size_t i = from; i < to; ++i) {
      x.push_back(all[i].first);
      y.push_back(all[i].second);
    }
  };
  if (ntest > 0) {
    split(ntest, all.size());
    const auto rt = train(o, x, y);
    std::size_t tp = 0, fp = 0, fn = 0, ok = 0;
    for (std::size_t i = 0; i < ntest; ++i) {
      const cv::Mat row(1, static_cast<int>(kLegFeatureCount), CV_32F, all[i].first.data());
      const bool leg = rt->predict(row) > 0.5f, truth = all[i].second == 1;
      ok += leg == truth;
      tp += leg && truth;
      fp += leg && !truth;
      fn += !leg && truth;
    }
    rep.test = ntest;
    rep.test_accuracy = static_cast<double>(ok) / static_cast<double>(ntest);
    rep.test_recall = tp + fn > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 0.0;
    rep.test_precision = tp + fp > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fp) : 0.0;
  }
  split(0, all.size());
  rep.train = x.size();
  const auto rt = train(o, x, y);
  if (o.out.has_parent_path()) fs::create_directories(o.out.parent_path());
  try {
    rt->save(o.out.string());
  } catch (const cv::Exception& e) {
    throw std::runtime_error("train-legs: cannot write " + o.out.string() + ": " + e.msg);
  }
  const auto forest = estimation::people::LegForest::load(o.out, kLegFeatureCount);
  rep.nodes = forest.nodes();
  rep.file_bytes = static_cast<std::size_t>(fs::file_size(o.out));
  return rep;
}

std::string train_legs_usage() {
  return "usage: carenav-eval train-legs [options]\n"
         "Trains the leg detector's single-segment leg classifier (legs.classifier.model), an OpenCV random\n"
         "forest on segment features: positives are leg segments of simulated scans (ETH/UCY trajectories in a\n"
         "furnished room, body, noise, mixed pixels and dropouts varied), negatives the static segments of a\n"
         "real stationary recording and the simulated walls and furniture. Never the evaluation recording.\n"
         "  --out FILE          model file (default config/tracking/leg_forest.yml.gz; .gz: compressed)\n"
         "  --data DIR          shared data folder with pedestrians/ and laser/ (default $CARENAV_DATA_DIR,\n"
         "                      else ../shared/data)\n"
         "  --negatives DIR     stationary recording (default <data>/laser/demo_stationary_simple_environment)\n"
         "  --seed S            seed of the simulation, the subsampling and the forest (default 1)\n"
         "  --trees N --depth D --min-samples M   forest size (default 40, 10, 5)\n"
         "  --sim-seconds S     simulated seconds per trajectory file and body variant (default 60)\n"
         "  --max-per-class N   samples kept per class (default 6000)\n"
         "  --real-positives    also take as legs the segments of the stationary recording that lie wholly in\n"
         "                      front of their beams' median range (people passing; at most half the legs)\n"
         "  --quiet             no report\n"
         "Same options and seed => the same model file. Exit status 0, 2 usage or configuration error, 1 failure.\n";
}

int run_train_legs(const std::vector<std::string>& args, const fs::path& data_dir) {
  TrainLegsOptions o;
  o.data_dir = data_dir;
  std::string error;
  for (std::size_t i = 0; i < args.size() && error.empty(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string* {
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) {
        error = a + ": needs a value";
        return nullptr;
      }
      return &args[++i];
    };
    auto integer = [&](int& out, int lo, int hi) {
      const std::string* v = value();
      if (v != nullptr && (!parse_number(*v, out) || out < lo || out > hi))
        error = a + " " + *v + ": must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    };
    if (a == "--help" || a == "-h") {
      std::cout << train_legs_usage();
      return kExitOk;
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--real-positives") {
      o.real_positives = true;
    } else if (a == "--out") {
      if (const auto* v = value()) o.out = *v;
    } else if (a == "--data") {
      if (const auto* v = value()) o.data_dir = *v;
    } else if (a == "--negatives") {
      if (const auto* v = value()) o.negatives = *v;
    } else if (a == "--seed") {
      const std::string* v = value();
      if (v != nullptr && !parse_number(*v, o.seed)) error = a + " " + *v + ": must be a non-negative integer";
    } else if (a == "--trees") {
      integer(o.trees, 1, 1000);
    } else if (a == "--depth") {
      integer(o.max_depth, 1, 30);
    } else if (a == "--min-samples") {
      integer(o.min_samples, 1, 100000);
    } else if (a == "--max-per-class") {
      integer(o.max_per_class, 10, 10000000);
    } else if (a == "--sim-seconds") {
      const std::string* v = value();
      if (v != nullptr && (!parse_number(*v, o.sim_seconds) || o.sim_seconds < 1.0 || o.sim_seconds > 3600.0))
        error = a + " " + *v + ": must be a number in [1, 3600]";
    } else {
      error = a + ": unknown option";
    }
  }
  if (!error.empty()) {
    std::cerr << "carenav-eval train-legs: " << error << "\n\n" << train_legs_usage();
    return kExitUsage;
  }
  TrainLegsReport r;
  try {
    r = train_legs(o);
  } catch (const ConfigError& e) {
    std::cerr << "carenav-eval train-legs: configuration error\n" << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "carenav-eval train-legs: failure: " << e.what() << "\n";
    return kExitFailure;
  }
  if (!o.quiet) {
    std::printf("train-legs: samples available: %zu leg segments (simulated), %zu static segments of %zu in the "
                "stationary recording, %zu simulated wall/furniture segments; %zu ambiguous skipped\n",
                r.positives, r.negatives_real, r.real_segments, r.negatives_sim, r.ambiguous);
    if (o.real_positives) std::printf("train-legs: %zu moving segments of the stationary recording taken as legs\n", r.positives_real);
    std::printf("train-legs: held out %zu: accuracy %.3f, leg recall %.3f, leg precision %.3f (p >= 0.5)\n", r.test,
                r.test_accuracy, r.test_recall, r.test_precision);
    std::printf("train-legs: %d trees, %zu nodes, trained on %zu samples; wrote %s (%zu bytes)\n", o.trees, r.nodes,
                r.train, o.out.string().c_str(), r.file_bytes);
  }
  return kExitOk;
}

}  // namespace carenav::eval
