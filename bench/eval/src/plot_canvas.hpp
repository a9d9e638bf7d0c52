#pragma once
// The map canvas of the eval pictures (suite trajectories, explain frames): the
// occupancy grid drawn in map orientation (y up), with a world → pixel mapping.
// Internal to carenav_eval. Not real-time safe.
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "carenav/core/grid.hpp"
#include "carenav/eval/episode.hpp"

namespace carenav::eval {

struct Canvas {
  cv::Mat img;
  GridGeometry g;  ///< the drawn window of the map
  int scale = 1;   ///< pixels per cell
  /// Pixel of a world point; far-away and non-finite points are clamped just outside.
  cv::Point px(double x, double y) const;
  /// Pixels per metre.
  double ppm() const { return scale / g.resolution; }
};

/// The cells of `map` inside [lo, hi] (world, m; the whole map when lo > hi),
/// scaled by a whole factor so that the longer side is at most about max_px.
Canvas draw_map(const OccupancyGrid& map, int max_px = 1200, Eigen::Vector2d lo = {1.0, 1.0},
                Eigen::Vector2d hi = {0.0, 0.0});

/// BGR colour of each outcome, the same in every picture.
cv::Scalar outcome_colour(EpisodeOutcome o);

/// cv::imwrite with the error as text. False with `error`.
bool write_png(const cv::Mat& img, const std::filesystem::path& file, std::string& error);

}  // namespace carenav::eval
