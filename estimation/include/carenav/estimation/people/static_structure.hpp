#pragma once
// Where the static structure is, for the cluster module (thesis §4.2.2, Fig. 4.3):
// laser points on walls and furniture are not people. Two sources:
//  - StaticMapField: a registered occupancy map; the Euclidean distance to the
//    nearest occupied cell is computed once (OpenCV's distanceTransform) and
//    looked up at each point's map position;
//  - OnlineStaticGrid: when no map is registered, a rolling occupancy grid in the
//    odometry frame accumulated from the scans (hit/miss log-odds, with decay, as
//    leg_tracker's local map does). A cell is static once it has been hit for long
//    enough that its log-odds passed `static_threshold`: walls are hit every scan,
//    a walking person's cells only for a few scans before the beams see through
//    them. (A person standing still long enough becomes static too: that is the
//    price of having no map.)
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/people/people_types.hpp"

namespace carenav::estimation::people {

class StaticMapField {
 public:
  /// Distance field of `map` (cells >= occupied_threshold are structure; unknown
  /// and free are not). Not real-time safe (allocates, runs the transform).
  void set_map(const OccupancyGrid& map, int occupied_threshold = 65);
  void clear();
  bool has_map() const { return !distance_.empty(); }
  /// m to the nearest structure; +inf outside the map or without one. Real-time safe.
  double distance(const Eigen::Vector2d& p_map) const;
  const GridGeometry& geometry() const { return geometry_; }

 private:
  GridGeometry geometry_;
  std::vector<float> distance_;  ///< m, row-major like the grid
};

struct OnlineStaticGridConfig {
  double size = 20.0;             ///< m, side of the square window centred near the laser
  double resolution = 0.10;       ///< m per cell
  double log_odds_hit = 0.35;     ///< added per scan to a cell with a return
  double log_odds_miss = 0.25;    ///< removed per scan from a cell a beam passes through
  double log_odds_max = 6.0;      ///< clamp
  double log_odds_min = -2.0;     ///< clamp
  double decay_rate = 0.5;        ///< log-odds per second a positive cell loses toward 0
  double static_threshold = 4.0;  ///< a cell with log-odds >= this is static (~12 scans of hits)
  int neighbourhood = 1;          ///< cells: a point is static if a cell within this many is
  double raytrace_range = 8.0;    ///< m, beams clear cells up to this range
  int raytrace_beam_stride = 3;   ///< every n-th beam clears (cost bound; hits use all beams)

  void validate(Validator& v) const;
};

class OnlineStaticGrid {
 public:
  /// Validates (throws ConfigError) and allocates. Not real-time safe.
  explicit OnlineStaticGrid(const OnlineStaticGridConfig& config);

  /// Whether a frame point lies on static structure, as of the last integrate().
  /// Real-time safe.
  bool is_static(double fx, double fy) const;
  /// Whether the point's own cell has been seen through recently: log-odds at or
  /// below -threshold (beams passed there and nothing returned). A return in such
  /// a cell is something that moved in; new structure lies in unknown cells.
  bool is_free(double fx, double fy, double threshold) const;
  /// Adds one scan (hits and misses) at time t; re-centres the window on the laser
  /// when it has moved a quarter window. Beams whose `no_hit` entry is non-zero
  /// (people: tracked or leg-shaped) add no hit but still clear the cells before
  /// them; an empty span: every valid beam is a hit. Real-time safe.
  void integrate(const ScanPoints& pts, TimeNs t, std::span<const std::uint8_t> no_hit = {});
  void reset();

  const GridGeometry& geometry() const { return geometry_; }
  std::uint64_t recentres() const { return recentres_; }
  /// Log-odds of the cell containing a frame point now (decay applied); 0 outside.
  double log_odds(double fx, double fy) const;

 private:
  struct Cell {
    float l = 0.0f;       ///< log-odds at t
    float t = 0.0f;       ///< s since the grid's epoch, when l was last written
    std::uint32_t hit_scan = 0, miss_scan = 0;  ///< scan id of the last hit / miss applied
  };
  float decayed(const Cell& c) const;
  void recentre(double fx, double fy);

  OnlineStaticGridConfig config_;
  GridGeometry geometry_;
  std::vector<Cell> cells_, scratch_;
  TimeNs epoch_ = 0;
  bool started_ = false;
  float now_ = 0.0f;
  std::uint32_t scan_id_ = 0;
  std::uint64_t recentres_ = 0;
};

}  // namespace carenav::estimation::people
