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
// A segment is "in front" on a side when the neighbouring return on that side is
// farther or absent. Walls and furniture wider than the patterns give nothing.
// A detection is the pattern's centre pushed `centre_offset` away from the laser
// (the returns lie on the legs' near surface), with a covariance along and across
// the beam.
#include <cstdint>
#include <span>
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/estimation/people/people_types.hpp"

namespace carenav::estimation::people {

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

  void validate(Validator& v) const;
};

struct LegDetectorStats {
  std::uint64_t scans = 0;
  std::uint64_t detections = 0;
  std::uint64_t dropped_over_capacity = 0;  ///< detections beyond max_detections
  std::uint64_t legs_apart = 0, one_leg_hidden = 0, legs_together = 0, single_legs = 0;
};

class LegDetector {
 public:
  /// Validates (throws ConfigError) and sizes the scratch for max_beams beams.
  /// Not real-time safe.
  LegDetector(const LegDetectorConfig& config, std::size_t max_beams);

  /// Detections of one scan, in the output frame of `points`. Real-time safe.
  std::span<const LegDetection> detect(const ScanPoints& points);

  std::span<const LegDetection> detections() const { return {detections_.data(), count_}; }
  const LegDetectorStats& stats() const { return stats_; }
  const LegDetectorConfig& config() const { return config_; }

 private:
  struct Segment {
    std::uint32_t first = 0, last = 0;  ///< beams (valid ones at both ends)
    std::uint32_t n = 0;                ///< valid beams
    double width = 0.0;                 ///< m
    double cx = 0.0, cy = 0.0;          ///< m, mean point, laser frame
    double range_first = 0.0, range_last = 0.0, range_mean = 0.0;
    bool front_left = false, front_right = false;  ///< in front of its neighbours on each side
    bool used = false;
  };
  void segment(const ScanPoints& pts);
  bool emit(const ScanPoints& pts, double lx, double ly, LegPattern pattern, std::uint32_t first, std::uint32_t last);
  double span(const ScanPoints& pts, std::uint32_t a, std::uint32_t b) const;
  double bulge(const ScanPoints& pts, const Segment& s) const;

  LegDetectorConfig config_;
  std::vector<Segment> segments_;
  std::size_t segment_count_ = 0;
  std::vector<LegDetection> detections_;
  std::size_t count_ = 0;
  LegDetectorStats stats_;
};

}  // namespace carenav::estimation::people
