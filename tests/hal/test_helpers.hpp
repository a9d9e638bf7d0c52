#pragma once
// Small helpers shared by the hal tests: temporary files and error-message checks.
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "carenav/core/grid.hpp"
#include "carenav/core/validation.hpp"

namespace carenav::hal::test {

/// A fresh directory per test, under gtest's temp dir.
inline std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) /
                              (std::string("carenav_hal_") + info->test_suite_name() + "_" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_file(const std::filesystem::path& p, const std::string& content) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << content;
}

/// Runs fn, expects a ConfigError whose message contains every part.
inline void expect_config_error(const std::function<void()>& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const auto& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
  }
}

/// An empty (free) grid with an occupied border one cell thick.
inline OccupancyGrid box_grid(int width, int height, double resolution, double origin_x = 0.0,
                              double origin_y = 0.0) {
  OccupancyGrid g;
  g.geometry = {resolution, origin_x, origin_y, width, height};
  g.cells.assign(g.geometry.size(), kCellFree);
  for (int x = 0; x < width; ++x) {
    g.cells[g.geometry.index(x, 0)] = kCellOccupied;
    g.cells[g.geometry.index(x, height - 1)] = kCellOccupied;
  }
  for (int y = 0; y < height; ++y) {
    g.cells[g.geometry.index(0, y)] = kCellOccupied;
    g.cells[g.geometry.index(width - 1, y)] = kCellOccupied;
  }
  return g;
}

}  // namespace carenav::hal::test
