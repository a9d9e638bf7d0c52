#pragma once
// Small worlds for integration tests: draw an occupancy grid, save it in
// map_server format in a temporary folder, and write a configuration next to it.
#include <filesystem>
#include <fstream>
#include <string>

#include "carenav/core/grid.hpp"
#include "carenav/hal/map/map_file.hpp"

namespace carenav::testing {

/// A fresh, empty temporary folder removed at destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ = std::filesystem::temp_directory_path() /
            ("carenav-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::filesystem::path path_;
};

/// A free rectangle of size_x × size_y metres with a one-cell wall all round.
inline OccupancyGrid walled_box(double size_x, double size_y, double resolution = 0.05) {
  OccupancyGrid g;
  g.geometry.resolution = resolution;
  g.geometry.width = static_cast<int>(std::lround(size_x / resolution));
  g.geometry.height = static_cast<int>(std::lround(size_y / resolution));
  g.cells.assign(g.geometry.size(), kCellFree);
  for (int x = 0; x < g.geometry.width; ++x) {
    g.cells[g.geometry.index(x, 0)] = kCellOccupied;
    g.cells[g.geometry.index(x, g.geometry.height - 1)] = kCellOccupied;
  }
  for (int y = 0; y < g.geometry.height; ++y) {
    g.cells[g.geometry.index(0, y)] = kCellOccupied;
    g.cells[g.geometry.index(g.geometry.width - 1, y)] = kCellOccupied;
  }
  return g;
}

/// Sets every cell whose centre lies in [x0, x1] × [y0, y1] (metres).
inline void fill(OccupancyGrid& g, double x0, double y0, double x1, double y1, std::int8_t value) {
  for (int cy = 0; cy < g.geometry.height; ++cy) {
    for (int cx = 0; cx < g.geometry.width; ++cx) {
      const auto c = g.geometry.centre(cx, cy);
      if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) g.cells[g.geometry.index(cx, cy)] = value;
    }
  }
}

inline std::filesystem::path write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file) << text;
  return file;
}

/// The settings every small test world shares; `body` adds start, goals, people, overrides.
inline std::string base_config(const std::string& map_yaml, const std::string& body) {
  return "map: " + map_yaml + "\n" + body;
}

}  // namespace carenav::testing
