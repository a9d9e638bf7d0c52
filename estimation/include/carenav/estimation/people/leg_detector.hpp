#pragma once
// Geometric leg detector (thesis §4.2.1, Fig. 4.2; after Bellotto & Hu): the scan
// is split into segments at range jumps, and three patterns are looked for, in
// this order, each segment used at most once:
//   legs apart (LA)   two segments of leg width a, both in front of what lies
//                     beside them, with background (farther returns or none)
//                     between them over a gap b;
//   one leg hidden    two adjacent segments, the second partly behind the first
//   (FS)              (a range step between them), outer sides in front;
//   legs together (SL) one segment of width c, as wide as two legs side by side;
//   single leg         (optional, off by default) a segment left over, of leg
//                      width, in front on both sides and convex towards the laser
//                      (its middle bulges out of the chord between its ends, as a
//                      cylinder's near surface does and a flat piece does not): one
//                      leg visible or two legs merged at range. Weaker evidence:
//                      a larger covariance, and the tracker gives it a lower birth
//                      weight, so static leg-like clutter needs confirmation.
//   classified leg     (optional, off by default: legs.classifier.model) a segment
//                      left over by the three patterns that a learnt random forest
//                      (leg_forest.hpp, on leg_features.hpp's features) calls a leg
//                      with probability >= threshold: one leg alone, as most people
//                      show at range or with one leg behind the other. Its position
//                      is the centre of the circle fitted to the segment, its
//                      covariance the fit's plus sigma² (the person's centre is up
//                      to a leg away).
// A segment is "in front" on a side when the neighbouring return on that side is
// farther or absent. Walls and furniture wider than the patterns give nothing.
// A detection is the pattern's centre pushed `centre_offset` away from the laser
// (the returns lie on the legs' near surface), with a covariance along and across
// the beam.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/estimation/people/leg_features.hpp"
#include "carenav/estimation/people/leg_forest.hpp"
#include "carenav/estimation/people/people_types.hpp"

namespace carenav::estimation::people {

struct LegClassifierConfig {
  std::string model;           ///< OpenCV RTrees file written by carenav-eval train-legs; empty: classifier off
  double threshold = 0.5;      ///< leg probability (fraction of trees) from which a segment is a detection
  int min_points = 3;          ///< beams on a classified segment
  double max_width = 0.30;     ///< m, wider segments are not classified
  double sigma = 0.10;         ///< m, standard deviation added to the fit's: the person's centre is up to a leg away
  double max_fit_sigma = 0.25; ///< m, a fitted centre less certain than this (or no fit) uses the mean point + centre_offset
  double fallback_sigma = 0.15;  ///< m, the detection standard deviation then

  void validate(Validator& v) const;
};

struct LegDetectorConfig {
  double jump_distance = 0.10;     ///< m, a range step above jump_distance + jump_ratio·range splits segments
  double jump_ratio = 0.02;        ///< per metre of range
  int max_invalid_gap = 1;         ///< invalid beams bridged inside a segment (drop-outs)
  int min_points = 2;              ///< beams in a leg segment
  double max_range = 10.0;         ///< m, segments farther than this are ignored (~2.5 beams on a leg at 0.25°)
  double leg_width_min = 0.04;     ///< m, a: width of one leg (endpoint distance plus one beam spacing)
  double leg_width_max = 0.20;     ///< m
  double hidden_leg_width_min = 0.02;  ///< m, a partly hidden leg may show less
  double legs_gap_max = 0.50;      ///< m, b: distance between the inner ends of two legs apart
  double legs_apart_span_max = 0.80;  ///< m, outer end to outer end of legs apart
  int max_background_segments = 2;    ///< segments allowed between two legs apart (seen between them)
  double together_width_min = 0.20;   ///< m, c: two legs side by side
  double together_width_max = 0.45;   ///< m
  double hidden_step_max = 0.40;      ///< m, range step between the front and the partly hidden leg
  double hidden_span_max = 0.50;      ///< m, outer end to outer end of the one-leg-hidden pattern
  double centre_offset = 0.06;        ///< m, pushed away from the laser: near surface to leg axis
  bool single_leg = false;            ///< also detect single legs (pattern kSingleLeg)
  int single_leg_min_points = 4;      ///< beams on a single leg (the bulge needs a few)
  double single_leg_min_bulge = 0.01; ///< m, mean distance of the middle points in front of the chord
  double single_leg_max_bulge = 0.08; ///< m, deeper than a leg's radius is a corner, not a leg
  double single_leg_sigma = 0.15;     ///< m, detection standard deviation (the person centre is a leg away)
  double sigma_along = 0.08;          ///< m, detection standard deviation along the beam
  double sigma_across = 0.08;         ///< m, across the beam
  int max_detections = 128;           ///< per scan; more are dropped and counted
  LegClassifierConfig classifier;

  void validate(Validator& v) const;
};

struct LegDetectorStats {
  std::uint64_t scans = 0;
  std::uint64_t detections = 0;
  std::uint64_t dropped_over_capacity = 0;  ///< detections beyond max_detections
  std::uint64_t legs_apart = 0, one_leg_hidden = 0, legs_together = 0, single_legs = 0;
  std::uint64_t classified_segments = 0;  ///< segments the classifier was asked about
  std::uint64_t classified_legs = 0;      ///< of which called legs (detections of kClassifiedLeg)
};

/// One segment of the last scan (beams between range jumps), laser frame.
struct LegSegment {
  std::uint32_t first = 0, last = 0;  ///< beams (valid ones at both ends)
  std::uint32_t n = 0;                ///< valid beams
  double width = 0.0;                 ///< m, endpoint distance plus one beam spacing
  double cx = 0.0, cy = 0.0;          ///< m, mean point, laser frame
  double range_first = 0.0, range_last = 0.0, range_mean = 0.0;
  bool front_left = false, front_right = false;  ///< in front of its neighbours on each side
  bool used = false;                  ///< taken by a detection
};

class LegDetector {
 public:
  /// Validates (throws ConfigError), loads the classifier's model when one is
  /// configured (ConfigError for a missing or corrupt file) and sizes the
  /// scratch for max_beams beams. Not real-time safe.
  LegDetector(const LegDetectorConfig& config, std::size_t max_beams);

  /// Detections of one scan, in the output frame of `points`. Real-time safe.
  std::span<const LegDetection> detect(const ScanPoints& points);

  std::span<const LegDetection> detections() const { return {detections_.data(), count_}; }
  const LegDetectorStats& stats() const { return stats_; }
  const LegDetectorConfig& config() const { return config_; }
  /// The segments of the last detect() (the trainer labels them).
  std::span<const LegSegment> segments() const { return {segments_.data(), segment_count_}; }
  /// Classifier features of segment k of the last detect() on `pts`, and its
  /// fitted circle. Real-time safe.
  void segment_features(const ScanPoints& pts, std::size_t k, LegFeatures& f, CircleFit& fit);
  const LegForest& forest() const { return forest_; }

 private:
  using Segment = LegSegment;
  void segment(const ScanPoints& pts);
  void classify(const ScanPoints& pts);
  bool emit(const ScanPoints& pts, double lx, double ly, LegPattern pattern, std::uint32_t first, std::uint32_t last,
            const Eigen::Matrix2d* R_laser = nullptr, double probability = 1.0);
  double span(const ScanPoints& pts, std::uint32_t a, std::uint32_t b) const;
  double bulge(const ScanPoints& pts, const Segment& s) const;

  LegDetectorConfig config_;
  LegForest forest_;                       ///< empty: classifier off
  std::vector<Eigen::Vector2d> seg_points_;  ///< valid points of one segment (scratch)
  std::vector<Segment> segments_;
  std::size_t segment_count_ = 0;
  std::vector<LegDetection> detections_;
  std::size_t count_ = 0;
  LegDetectorStats stats_;
};

}  // namespace carenav::estimation::people
