#include "plot_canvas.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>

namespace carenav::eval {

cv::Point Canvas::px(double x, double y) const {
  auto clamp = [](double v, double lim) { return std::isfinite(v) ? std::clamp(v, -lim, 2.0 * lim) : -lim; };
  const double u = clamp((x - g.origin_x) / g.resolution * scale, img.cols);
  const double w = clamp((g.size_y() - (y - g.origin_y)) / g.resolution * scale, img.rows);
  return {static_cast<int>(u), static_cast<int>(w)};
}

Canvas draw_map(const OccupancyGrid& map, int max_px, Eigen::Vector2d lo, Eigen::Vector2d hi) {
  const GridGeometry& m = map.geometry;
  int cx0 = 0, cy0 = 0, cx1 = m.width, cy1 = m.height;  // [c0, c1)
  if (lo.x() <= hi.x() && lo.y() <= hi.y()) {
    const Eigen::Vector2i a = m.cell(lo.x(), lo.y());
    const Eigen::Vector2i b = m.cell(hi.x(), hi.y());
    cx0 = std::clamp(a.x(), 0, m.width - 1);
    cy0 = std::clamp(a.y(), 0, m.height - 1);
    cx1 = std::clamp(b.x() + 1, cx0 + 1, m.width);
    cy1 = std::clamp(b.y() + 1, cy0 + 1, m.height);
  }
  Canvas c;
  c.g = m;
  c.g.origin_x = m.origin_x + cx0 * m.resolution;
  c.g.origin_y = m.origin_y + cy0 * m.resolution;
  c.g.width = std::max(1, cx1 - cx0);
  c.g.height = std::max(1, cy1 - cy0);
  c.scale = std::max(1, max_px / std::max(c.g.width, c.g.height));
  c.img = cv::Mat(c.g.height * c.scale, c.g.width * c.scale, CV_8UC3, cv::Scalar(190, 190, 190));
  for (int cy = 0; cy < c.g.height; ++cy) {
    for (int cx = 0; cx < c.g.width; ++cx) {
      const auto v = map.at(cx0 + cx, cy0 + cy);
      const cv::Vec3b col = v == kCellFree ? cv::Vec3b(250, 250, 250) : v == kCellOccupied ? cv::Vec3b(40, 40, 40)
                                                                                            : cv::Vec3b(190, 190, 190);
      c.img(cv::Rect(cx * c.scale, (c.g.height - 1 - cy) * c.scale, c.scale, c.scale)).setTo(col);
    }
  }
  return c;
}

cv::Scalar outcome_colour(EpisodeOutcome o) {
  switch (o) {
    case EpisodeOutcome::Success: return {80, 170, 60};
    case EpisodeOutcome::CollisionPerson: return {40, 40, 220};
    case EpisodeOutcome::CollisionWall: return {30, 30, 120};
    case EpisodeOutcome::Timeout: return {30, 160, 240};
    case EpisodeOutcome::Stuck: return {170, 80, 150};
    case EpisodeOutcome::Error: return {150, 150, 150};
  }
  return {0, 0, 0};
}

bool write_png(const cv::Mat& img, const std::filesystem::path& file, std::string& error) {
  try {
    if (cv::imwrite(file.string(), img)) return true;
    error = "cannot write " + file.string();
  } catch (const cv::Exception& e) {
    error = "cannot write " + file.string() + ": " + e.what();
  }
  return false;
}

}  // namespace carenav::eval
