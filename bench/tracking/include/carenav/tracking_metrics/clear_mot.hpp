#pragma once
// CLEAR-MOT (Bernardin & Stiefelhagen 2008) in the protocol of the
// leg_tracker_benchmarks evaluation (Leigh et al., ICRA 2015), frame by frame:
//  1. a previous (track id → truth id) match is kept when both are still present
//     and closer than the threshold (0.75 m);
//  2. the remaining tracks and truths are matched by minimum total distance
//     (Hungarian); pairs closer than the threshold are matches;
//  3. unmatched tracks are false positives, unmatched truths misses;
//  4. a match is an ID switch when its track was last matched to another truth,
//     or when the track is new but its truth was last matched to another track;
//     otherwise it is correct;
//  5. the previous-match table drops every entry sharing a track or a truth with
//     this frame's matches and takes the new ones (other entries stay).
// MOTA = 1 − (misses + false positives + ID switches) / truths;
// MOTP = mean distance of the matches (m).
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace carenav::tracking_metrics {

struct LabelledPoint {
  std::int64_t id = 0;
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
};

struct ClearMotCounts {
  std::uint64_t objects = 0;  ///< truths
  std::uint64_t matches = 0;  ///< correct + ID switches
  std::uint64_t correct = 0;
  std::uint64_t id_switches = 0;
  std::uint64_t misses = 0;
  std::uint64_t false_positives = 0;
  double distance_sum = 0.0;  ///< m, over the matches

  ClearMotCounts& operator+=(const ClearMotCounts& o);
  /// NaN without truths.
  double mota() const;
  /// NaN without matches.
  double motp() const;
};

/// One match of the last scored frame (for per-person figures).
struct ClearMotMatch {
  std::int64_t track_id = 0;
  std::int64_t truth_id = 0;
  double distance = 0.0;  ///< m
  bool id_switch = false;
};

class ClearMot {
 public:
  explicit ClearMot(double threshold = 0.75) : threshold_(threshold) {}

  /// Scores one frame (one annotated scan) and adds it to the totals. Ids must be
  /// unique within a frame. Not real-time safe.
  ClearMotCounts add_frame(std::span<const LabelledPoint> truth, std::span<const LabelledPoint> tracks);

  const ClearMotCounts& totals() const { return totals_; }
  /// The matches of the last add_frame(), in track order.
  const std::vector<ClearMotMatch>& last_matches() const { return last_; }
  /// Forgets the previous matches (a new recording); the totals stay.
  void new_sequence() { previous_.clear(); }

 private:
  double threshold_;
  std::map<std::int64_t, std::int64_t> previous_;  ///< track id → truth id
  ClearMotCounts totals_;
  std::vector<ClearMotMatch> last_;
};

}  // namespace carenav::tracking_metrics
