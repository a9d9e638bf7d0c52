#include "carenav/estimation/people/leg_detector.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace carenav::estimation::people {
namespace {

bool finite_positive(double x) { return std::isfinite(x) && x > 0.0; }

LegDetectorConfig validated(const LegDetectorConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "people.legs");
  return c;
}

}  // namespace

void LegClassifierConfig::validate(Validator& v) const {
  v.check(model.empty() || std::filesystem::is_regular_file(model), "model", model,
          "no such file (an OpenCV RTrees model from carenav-eval train-legs; empty: classifier off)");
  v.check(std::isfinite(threshold) && threshold > 0.0 && threshold <= 1.0, "threshold", threshold, "must be in (0, 1]");
  v.check(min_points >= 3 && min_points <= 10000, "min_points", min_points, "must be in [3, 10000] (a circle needs 3)");
  v.check(finite_positive(max_width) && max_width <= 2.0, "max_width", max_width, "must be in (0, 2] m");
  v.check(finite_positive(sigma), "sigma", sigma, "must be > 0");
  v.check(finite_positive(max_fit_sigma), "max_fit_sigma", max_fit_sigma, "must be > 0");
  v.check(finite_positive(fallback_sigma), "fallback_sigma", fallback_sigma, "must be > 0");
}

void LegDetectorConfig::validate(Validator& v) const {
  v.check(std::isfinite(jump_distance) && jump_distance > 0.0, "jump_distance", jump_distance, "must be > 0");
  v.check(std::isfinite(jump_ratio) && jump_ratio >= 0.0, "jump_ratio", jump_ratio, "must be >= 0");
  v.check(max_invalid_gap >= 0 && max_invalid_gap <= 16, "max_invalid_gap", max_invalid_gap, "must be in [0, 16]");
  v.check(min_points >= 1, "min_points", min_points, "must be >= 1");
  v.check(finite_positive(max_range), "max_range", max_range, "must be > 0");
  v.check(finite_positive(leg_width_min), "leg_width_min", leg_width_min, "must be > 0");
  v.check(std::isfinite(leg_width_max) && leg_width_max >= leg_width_min, "leg_width_max", leg_width_max,
          "must be >= leg_width_min");
  v.check(finite_positive(hidden_leg_width_min) && hidden_leg_width_min <= leg_width_max, "hidden_leg_width_min",
          hidden_leg_width_min, "must be > 0 and <= leg_width_max");
  v.check(std::isfinite(legs_gap_max) && legs_gap_max >= 0.0, "legs_gap_max", legs_gap_max, "must be >= 0");
  v.check(std::isfinite(legs_apart_span_max) && legs_apart_span_max >= 2.0 * leg_width_min, "legs_apart_span_max",
          legs_apart_span_max, "must be >= 2 * leg_width_min");
  v.check(max_background_segments >= 0 && max_background_segments <= 8, "max_background_segments",
          max_background_segments, "must be in [0, 8]");
  v.check(finite_positive(together_width_min), "together_width_min", together_width_min, "must be > 0");
  v.check(std::isfinite(together_width_max) && together_width_max >= together_width_min, "together_width_max",
          together_width_max, "must be >= together_width_min");
  v.check(finite_positive(hidden_step_max), "hidden_step_max", hidden_step_max, "must be > 0");
  v.check(finite_positive(hidden_span_max), "hidden_span_max", hidden_span_max, "must be > 0");
  v.check(std::isfinite(centre_offset) && centre_offset >= 0.0 && centre_offset < 0.5, "centre_offset", centre_offset,
          "must be in [0, 0.5)");
  v.check(single_leg_min_points >= 3, "single_leg_min_points", single_leg_min_points, "must be >= 3 (a bulge needs a middle)");
  v.check(std::isfinite(single_leg_min_bulge) && single_leg_min_bulge >= 0.0, "single_leg_min_bulge",
          single_leg_min_bulge, "must be >= 0");
  v.check(std::isfinite(single_leg_max_bulge) && single_leg_max_bulge > single_leg_min_bulge, "single_leg_max_bulge",
          single_leg_max_bulge, "must be > single_leg_min_bulge");
  v.check(finite_positive(single_leg_sigma), "single_leg_sigma", single_leg_sigma, "must be > 0");
  v.check(finite_positive(sigma_along), "sigma_along", sigma_along, "must be > 0");
  v.check(finite_positive(sigma_across), "sigma_across", sigma_across, "must be > 0");
  v.check(max_detections >= 1 && max_detections <= 65536, "max_detections", max_detections, "must be in [1, 65536]");
  v.nested("classifier", classifier);
}

LegDetector::LegDetector(const LegDetectorConfig& config, std::size_t max_beams)
    : config_(validated(config)),
      forest_(config.classifier.model.empty() ? LegForest{} : LegForest::load(config.classifier.model, kLegFeatureCount)),
      seg_points_(max_beams + 1),
      segments_(max_beams + 1),
      detections_(static_cast<std::size_t>(config.max_detections)) {}

double LegDetector::span(const ScanPoints& pts, std::uint32_t a, std::uint32_t b) const {
  const auto& pa = pts[a];
  const auto& pb = pts[b];
  // One beam spacing added: the endpoints sample the object, they do not bound it.
  const double spacing = std::abs(pts.angle_increment()) * 0.5 * (pa.range + pb.range);
  return std::hypot(pa.lx - pb.lx, pa.ly - pb.ly) + spacing;
}

double LegDetector::bulge(const ScanPoints& pts, const Segment& s) const {
  // Mean distance of the interior points from the chord first-last, positive
  // towards the laser (the origin of the laser frame).
  const auto& a = pts[s.first];
  const auto& b = pts[s.last];
  const double ux = b.lx - a.lx, uy = b.ly - a.ly, len = std::hypot(ux, uy);
  if (len < 1e-6) return 0.0;
  // Unit normal of the chord, oriented towards the laser.
  double nx = -uy / len, ny = ux / len;
  if (nx * (-a.lx) + ny * (-a.ly) < 0.0) { nx = -nx; ny = -ny; }
  double sum = 0.0;
  std::uint32_t n = 0;
  for (std::uint32_t i = s.first + 1; i < s.last; ++i) {
    const auto& p = pts[i];
    if (!p.valid) continue;
    sum += nx * (p.lx - a.lx) + ny * (p.ly - a.ly);
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

void LegDetector::segment(const ScanPoints& pts) {
  segment_count_ = 0;
  const std::size_t n = pts.size();
  std::size_t i = 0;
  while (i < n) {
    if (!pts[i].valid) { ++i; continue; }
    Segment s;
    s.first = static_cast<std::uint32_t>(i);
    double sx = pts[i].lx, sy = pts[i].ly, sr = pts[i].range;
    std::uint32_t count = 1;
    std::size_t last = i;
    std::size_t j = i + 1;
    for (; j < n; ++j) {
      if (!pts[j].valid) {
        if (static_cast<int>(j - last - 1) >= config_.max_invalid_gap) break;
        continue;
      }
      const double r0 = pts[last].range, r1 = pts[j].range;
      if (std::abs(r1 - r0) > config_.jump_distance + config_.jump_ratio * std::min(r0, r1)) break;
      sx += pts[j].lx; sy += pts[j].ly; sr += pts[j].range;
      ++count;
      last = j;
    }
    s.last = static_cast<std::uint32_t>(last);
    s.n = count;
    s.cx = sx / count;
    s.cy = sy / count;
    s.range_first = pts[s.first].range;
    s.range_last = pts[s.last].range;
    s.range_mean = sr / count;
    s.width = span(pts, s.first, s.last);
    segments_[segment_count_++] = s;
    i = last + 1;
  }
  // In front on a side: no return right beside it, or the neighbouring return is farther.
  for (std::size_t k = 0; k < segment_count_; ++k) {
    Segment& s = segments_[k];
    s.front_left = true;
    if (k > 0) {
      const Segment& p = segments_[k - 1];
      if (p.last + 1 + static_cast<std::uint32_t>(config_.max_invalid_gap) >= s.first)
        s.front_left = p.range_last > s.range_first;
    }
    s.front_right = true;
    if (k + 1 < segment_count_) {
      const Segment& q = segments_[k + 1];
      if (s.last + 1 + static_cast<std::uint32_t>(config_.max_invalid_gap) >= q.first)
        s.front_right = q.range_first > s.range_last;
    }
  }
}

bool LegDetector::emit(const ScanPoints& pts, double lx, double ly, LegPattern pattern, std::uint32_t first,
                       std::uint32_t last, const Eigen::Matrix2d* R_laser, double probability) {
  if (count_ >= detections_.size()) {
    ++stats_.dropped_over_capacity;
    return false;
  }
  const double r = std::hypot(lx, ly);
  if (r > 1e-9 && R_laser == nullptr) {
    lx += config_.centre_offset * lx / r;
    ly += config_.centre_offset * ly / r;
  }
  const Pose2& X = pts.X_frame_laser();
  LegDetection& d = detections_[count_++];
  d.m.z = X.transform({lx, ly});
  const bool single = pattern == LegPattern::kSingleLeg;
  if (R_laser != nullptr) {
    const double c = std::cos(X.yaw), s = std::sin(X.yaw);
    Eigen::Matrix2d rot;
    rot << c, -s, s, c;
    d.m.R = rot * *R_laser * rot.transpose();
  } else {
    d.m.R = beam_covariance(std::atan2(ly, lx) + X.yaw, single ? config_.single_leg_sigma : config_.sigma_along,
                            single ? config_.single_leg_sigma : config_.sigma_across);
  }
  d.pattern = pattern;
  d.probability = probability;
  d.first_beam = first;
  d.last_beam = last;
  ++stats_.detections;
  switch (pattern) {
    case LegPattern::kLegsApart: ++stats_.legs_apart; break;
    case LegPattern::kOneLegHidden: ++stats_.one_leg_hidden; break;
    case LegPattern::kLegsTogether: ++stats_.legs_together; break;
    case LegPattern::kSingleLeg: ++stats_.single_legs; break;
    case LegPattern::kClassifiedLeg: ++stats_.classified_legs; break;
  }
  return true;
}

void LegDetector::segment_features(const ScanPoints& pts, std::size_t k, LegFeatures& f, CircleFit& fit) {
  const Segment& s = segments_[k];
  std::size_t n = 0;
  for (std::uint32_t i = s.first; i <= s.last && n < seg_points_.size(); ++i) {
    if (!pts[i].valid) continue;
    seg_points_[n++] = Eigen::Vector2d(pts[i].lx, pts[i].ly);
  }
  leg_features({seg_points_.data(), n}, !s.front_left, !s.front_right, f, fit);
}

void LegDetector::classify(const ScanPoints& pts) {
  const auto& c = config_.classifier;
  LegFeatures f;
  CircleFit fit;
  for (std::size_t k = 0; k < segment_count_; ++k) {
    Segment& a = segments_[k];
    if (a.used || a.range_mean > config_.max_range || a.n < static_cast<std::uint32_t>(c.min_points) ||
        a.width > c.max_width)
      continue;
    segment_features(pts, k, f, fit);
    ++stats_.classified_segments;
    const double p = forest_.probability(f);
    if (p < c.threshold) continue;
    // The fitted centre when the fit is tight enough, else the mean point pushed to the leg axis.
    const bool use_fit = fit.ok && fit.radius <= config_.leg_width_max &&
                         fit.centre_cov.trace() <= c.max_fit_sigma * c.max_fit_sigma;
    double lx = fit.centre.x(), ly = fit.centre.y();
    Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * (c.sigma * c.sigma);
    if (use_fit) {
      R += fit.centre_cov;
    } else {
      const double r = std::hypot(a.cx, a.cy);
      lx = a.cx + (r > 1e-9 ? config_.centre_offset * a.cx / r : 0.0);
      ly = a.cy + (r > 1e-9 ? config_.centre_offset * a.cy / r : 0.0);
      R = Eigen::Matrix2d::Identity() * (c.fallback_sigma * c.fallback_sigma);
    }
    if (emit(pts, lx, ly, LegPattern::kClassifiedLeg, a.first, a.last, &R, p)) a.used = true;
  }
}

std::span<const LegDetection> LegDetector::detect(const ScanPoints& pts) {
  ++stats_.scans;
  count_ = 0;
  segment(pts);
  const auto& c = config_;
  auto in_range = [&](const Segment& s) { return s.range_mean <= c.max_range; };
  auto leg_wide = [&](const Segment& s, double min_w) {
    return s.n >= static_cast<std::uint32_t>(c.min_points) && s.width >= min_w && s.width <= c.leg_width_max;
  };
  const std::size_t ns = segment_count_;

  // Legs apart: both legs in front on both sides, only background between them.
  for (std::size_t k = 0; k < ns; ++k) {
    Segment& a = segments_[k];
    if (a.used || !in_range(a) || !leg_wide(a, c.leg_width_min) || !a.front_left || !a.front_right) continue;
    for (std::size_t m = k + 1; m < ns && m <= k + 1 + static_cast<std::size_t>(c.max_background_segments); ++m) {
      Segment& b = segments_[m];
      bool background = true;  // every segment between is behind both legs
      for (std::size_t q = k + 1; q < m; ++q) {
        // Specks (the grazing edge of a leg splits off at a range jump) are not evidence.
        if (segments_[q].n < static_cast<std::uint32_t>(c.min_points)) continue;
        const double behind = std::max(a.range_last, b.range_first) + c.jump_distance;
        if (segments_[q].range_mean < behind) background = false;
      }
      if (!background) break;
      if (b.used || !in_range(b) || !leg_wide(b, c.leg_width_min) || !b.front_left || !b.front_right) continue;
      const double gap = std::hypot(pts[a.last].lx - pts[b.first].lx, pts[a.last].ly - pts[b.first].ly);
      if (gap > c.legs_gap_max) break;  // farther segments only get farther in angle
      if (span(pts, a.first, b.last) > c.legs_apart_span_max) break;
      if (emit(pts, 0.5 * (a.cx + b.cx), 0.5 * (a.cy + b.cy), LegPattern::kLegsApart, a.first, b.last)) {
        a.used = b.used = true;
      }
      break;
    }
  }
  // One leg partly hidden: adjacent segments with a range step between them.
  for (std::size_t k = 0; k + 1 < ns; ++k) {
    Segment& a = segments_[k];
    Segment& b = segments_[k + 1];
    if (a.used || b.used || !in_range(a) || !in_range(b)) continue;
    if (a.last + 1 + static_cast<std::uint32_t>(c.max_invalid_gap) < b.first) continue;  // not adjacent
    const double step = std::abs(a.range_last - b.range_first);
    if (step > c.hidden_step_max) continue;
    if (!a.front_left || !b.front_right) continue;
    if (!leg_wide(a, c.hidden_leg_width_min) || !leg_wide(b, c.hidden_leg_width_min)) continue;
    // The nearer one must be a whole leg; the farther one is the hidden one.
    const Segment& front = a.range_mean < b.range_mean ? a : b;
    if (front.width < c.leg_width_min) continue;
    if (span(pts, a.first, b.last) > c.hidden_span_max) continue;
    if (emit(pts, 0.5 * (a.cx + b.cx), 0.5 * (a.cy + b.cy), LegPattern::kOneLegHidden, a.first, b.last)) {
      a.used = b.used = true;
    }
  }
  // Legs together: one segment two legs wide.
  for (std::size_t k = 0; k < ns; ++k) {
    Segment& a = segments_[k];
    if (a.used || !in_range(a) || !a.front_left || !a.front_right) continue;
    if (a.n < static_cast<std::uint32_t>(c.min_points) || a.width < c.together_width_min ||
        a.width > c.together_width_max)
      continue;
    if (emit(pts, a.cx, a.cy, LegPattern::kLegsTogether, a.first, a.last)) a.used = true;
  }
  // Classified legs: what is left, as the forest sees it.
  if (!forest_.empty()) classify(pts);
  // Single legs: what is left of leg width, isolated and convex towards the laser.
  if (c.single_leg) {
    for (std::size_t k = 0; k < ns; ++k) {
      Segment& a = segments_[k];
      if (a.used || !in_range(a) || !a.front_left || !a.front_right) continue;
      if (a.n < static_cast<std::uint32_t>(c.single_leg_min_points) || a.width < c.leg_width_min ||
          a.width > c.leg_width_max)
        continue;
      const double h = bulge(pts, a);
      if (h < c.single_leg_min_bulge || h > c.single_leg_max_bulge) continue;
      if (emit(pts, a.cx, a.cy, LegPattern::kSingleLeg, a.first, a.last)) a.used = true;
    }
  }
  return detections();
}

}  // namespace carenav::estimation::people
