#pragma once
// Vocabulary of the laser people tracker (DESIGN §4.5): the per-beam points of a
// scan, the measurements the detectors produce and the tracks the filters emit.
// "frame" below is the tracker's output frame: map when the pose given to the
// tracker is X_map_base, odom when it is X_odom_base, the laser's own frame
// when the pose is the identity and the laser sits at the base origin.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"

namespace carenav::estimation::people {

/// A position measurement in the output frame with its covariance (a leg
/// detection or a cluster centre).
struct Measurement {
  Eigen::Vector2d z = Eigen::Vector2d::Zero();               ///< m
  Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 0.01;  ///< m²
  /// Multiplies the filter's clutter intensity at this measurement (a spatially
  /// varying κ(z)): below 1 where clutter is unlikely. Non-finite or <= 0: 1.
  double clutter_scale = 1.0;
};

/// Which leg pattern produced a detection (thesis Fig. 4.2).
enum class LegPattern : std::uint8_t {
  kLegsApart = 0,      ///< two leg-wide segments with background between them
  kOneLegHidden = 1,   ///< two adjacent segments, one partly behind the other
  kLegsTogether = 2,   ///< one segment as wide as two legs side by side
  kSingleLeg = 3,      ///< one leg-wide, convex segment alone (optional, weaker evidence)
  kClassifiedLeg = 4,  ///< one segment the learnt classifier calls a leg (optional, legs.classifier)
};

struct LegDetection {
  Measurement m;
  LegPattern pattern = LegPattern::kLegsApart;
  std::uint32_t first_beam = 0;  ///< beam range the pattern covers
  std::uint32_t last_beam = 0;
  double probability = 1.0;  ///< the classifier's leg probability (kClassifiedLeg); 1 for the patterns
};

/// One tracked person in the output frame.
struct PersonTrack {
  std::uint32_t label = 0;  ///< identity, stable while the track lives (1-based)
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  ///< m
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  ///< m/s
  Eigen::Matrix4d cov = Eigen::Matrix4d::Identity();  ///< [x, y, vx, vy]
  double weight = 0.0;  ///< existence weight in [0, 1] (PHD mass of the label, capped at 1)
  double p_standing = 0.0;  ///< share of the standing motion mode (GM-PHD with stop_rate > 0; else 0)
};

/// Why some beams of a scan were not used.
struct BeamCounts {
  std::uint64_t valid = 0;
  std::uint64_t nan = 0;        ///< NaN ranges
  std::uint64_t inf = 0;        ///< ±inf ranges
  std::uint64_t below_min = 0;  ///< zero, negative or below range_min
  std::uint64_t max_range = 0;  ///< at or beyond range_max (no return)
  BeamCounts& operator+=(const BeamCounts& o) {
    valid += o.valid; nan += o.nan; inf += o.inf; below_min += o.below_min; max_range += o.max_range;
    return *this;
  }
};

/// The beams of one scan as points in the laser and the output frames, with the
/// invalid ones flagged (never used by any module). Sized once; fill() does not
/// allocate.
class ScanPoints {
 public:
  struct Beam {
    double lx = 0.0, ly = 0.0;  ///< m, laser frame
    double fx = 0.0, fy = 0.0;  ///< m, output frame
    double range = 0.0;         ///< m
    bool valid = false;
  };

  /// Not real-time safe (allocates max_beams entries).
  explicit ScanPoints(std::size_t max_beams);

  /// Converts a scan seen from X_frame_laser. Returns false (and fills nothing)
  /// when the scan has more beams than the capacity. Real-time safe.
  bool fill(const LaserScan& scan, const Pose2& X_frame_laser);

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return beams_.size(); }
  const Beam& operator[](std::size_t i) const { return beams_[i]; }
  const BeamCounts& counts() const { return counts_; }
  const Pose2& X_frame_laser() const { return X_frame_laser_; }
  double angle_min() const { return angle_min_; }
  double angle_increment() const { return angle_increment_; }

 private:
  std::vector<Beam> beams_;
  std::size_t size_ = 0;
  BeamCounts counts_;
  Pose2 X_frame_laser_;
  double angle_min_ = 0.0;
  double angle_increment_ = 0.0;
};

/// Covariance of a point seen at `bearing_frame` (direction from the laser in the
/// output frame): sigma_along along the beam, sigma_across across it.
Eigen::Matrix2d beam_covariance(double bearing_frame, double sigma_along, double sigma_across);

}  // namespace carenav::estimation::people
