#pragma once
// Occupancy-grid maps in ROS map_server format: a YAML file naming a greyscale
// image (PGM P5/P2 or PNG) plus resolution, origin and thresholds.
#include <filesystem>
#include <string>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"

namespace carenav::hal {

/// The keys of a map_server YAML file. `image` is resolved against the YAML's folder.
struct MapMetadata {
  std::filesystem::path image;
  double resolution = 0.0;                         ///< m per cell, > 0
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< m, m, rad: lower-left corner of the image; yaw must be 0
  bool negate = false;                             ///< true: white is occupied
  double occupied_thresh = 0.65;                   ///< occupancy probability above which a cell is occupied
  double free_thresh = 0.196;                      ///< occupancy probability below which a cell is free
  std::string mode = "trinary";                    ///< only "trinary" is supported
};

/// Reads and checks the YAML only (the image is not opened). Unknown keys are
/// rejected so that a misspelt threshold cannot silently fall back to its default.
/// Throws ConfigError "<file>: <key> = <value>: <rule>" (with the line for YAML
/// syntax errors). Not real-time safe.
MapMetadata load_map_metadata(const std::filesystem::path& yaml_path);

/// Loads YAML + image. Top image row = largest y. Occupancy p = (255 - v) / 255
/// (v / 255 with negate; colour images use the mean of their colour channels):
/// p > occupied_thresh → 100, p < free_thresh → 0, otherwise -1.
/// Throws ConfigError naming the file, the key, the value and the rule for a
/// missing file, YAML syntax error, missing or wrong-typed key, out-of-range value,
/// non-zero origin yaw, or a missing, undecodable, empty or non-8-bit image.
/// Not real-time safe.
OccupancyGrid load_map_server(const std::filesystem::path& yaml_path);

/// Writes `<yaml stem>.pgm` (P5; 254 free, 0 occupied, 205 unknown, top row =
/// largest y) next to `yaml_path`, and the YAML (thresholds 0.65 / 0.196). Cell
/// values between 0 and 100 map like map_saver: ≥ 65 occupied, ≤ 19 free.
/// Throws ConfigError for an inconsistent grid, std::runtime_error when a file
/// cannot be written. Not real-time safe.
void save_map_server(const OccupancyGrid& grid, const std::filesystem::path& yaml_path);

}  // namespace carenav::hal
