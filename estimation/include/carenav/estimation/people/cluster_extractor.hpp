#pragma once
// The cluster module (thesis §4.2.2, Fig. 4.3): points on static structure are
// removed, the rest are clustered by Euclidean distance and the person-sized
// clusters' centres become the filter's measurements.
//
// Clustering is single-linkage in scan order: a point joins the cluster of the
// previous kept point when within `tolerance` of it. After static removal the
// kept points of one person are consecutive in the scan even when a wall was
// seen between the legs, so this finds the same clusters as an all-pairs
// Euclidean clustering of laser points, in O(beams).
#include <cstdint>
#include <span>
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/estimation/people/people_types.hpp"
#include "carenav/estimation/people/static_structure.hpp"

namespace carenav::estimation::people {

struct ClusterConfig {
  double static_margin = 0.15;  ///< m, points closer than this to mapped structure are structure
  double tolerance = 0.30;      ///< m, largest gap between consecutive points of one cluster
  int min_points = 3;           ///< per person-sized cluster
  int max_points = 400;
  double min_width = 0.05;      ///< m, first-to-last point distance
  double max_width = 1.00;      ///< m
  double max_range = 15.0;      ///< m, points farther than this are ignored
  double centre_offset = 0.08;  ///< m, pushed away from the laser: visible surface to body centre
  double sigma = 0.10;          ///< m, centre standard deviation added to a quarter of the points' spread
  int max_clusters = 256;       ///< per scan; more are dropped and counted
  double free_log_odds = 0.2;   ///< a cell at or below -this log-odds is free (free_fraction)

  void validate(Validator& v) const;
};

struct ClusterStats {
  std::uint64_t points_static = 0;  ///< removed as structure
  std::uint64_t points_kept = 0;
  std::uint64_t clusters = 0;       ///< person-sized, emitted
  std::uint64_t rejected_size = 0;  ///< clusters outside the size limits
  std::uint64_t dropped_over_capacity = 0;
};

struct Cluster {
  Measurement m;
  std::uint32_t first_beam = 0, last_beam = 0, points = 0;
  double width = 0.0;  ///< m
  /// Share of the points in cells the online grid holds as free (seen through by
  /// earlier scans): evidence of motion. 0 without an online grid, or when
  /// extract() was not asked for it.
  double free_fraction = 0.0;
};

class ClusterExtractor {
 public:
  /// Validates (throws ConfigError) and sizes the scratch. Not real-time safe.
  ClusterExtractor(const ClusterConfig& config, std::size_t max_beams);

  /// Clusters of one scan. Static structure comes from `map` when it has a map,
  /// else from `grid` when given, else nothing is removed. Real-time safe.
  /// With free_fraction, each cluster's free_fraction is looked up in the online
  /// grid (one cell read per point; only when the caller uses it).
  std::span<const Cluster> extract(const ScanPoints& pts, const StaticMapField* map, const OnlineStaticGrid* grid,
                                   bool free_fraction = false);

  std::span<const Cluster> clusters() const { return {clusters_.data(), count_}; }
  /// Which beams were removed as structure in the last extract() (for the log).
  bool beam_static(std::size_t i) const { return static_[i] != 0; }
  const ClusterStats& stats() const { return stats_; }

 private:
  void close(const ScanPoints& pts, std::uint32_t first, std::uint32_t last, std::uint32_t n,
             const OnlineStaticGrid* grid);

  ClusterConfig config_;
  std::vector<std::uint8_t> static_;
  std::vector<std::uint32_t> members_;  ///< kept beams of the open cluster
  std::vector<Cluster> clusters_;
  std::size_t count_ = 0;
  ClusterStats stats_;
};

}  // namespace carenav::estimation::people
