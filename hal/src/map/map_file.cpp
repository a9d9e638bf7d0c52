#include "carenav/hal/map/map_file.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "carenav/core/validation.hpp"

namespace carenav::hal {
namespace {

namespace fs = std::filesystem;

/// "<file>:<line>" for a YAML node (yaml-cpp lines are 0-based).
std::string where(const fs::path& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return file.string();
  return file.string() + ":" + std::to_string(m.line + 1);
}

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& value,
                       const std::string& rule) {
  throw ConfigError(source + ": " + key + " = " + value + ": " + rule);
}

std::string scalar_text(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsSequence()) return "(a sequence)";
  if (node.IsMap()) return "(a mapping)";
  return "(null)";
}

double read_number(const fs::path& file, const YAML::Node& node, const std::string& key) {
  double v = 0.0;
  bool ok = node.IsScalar();
  if (ok) {
    try {
      v = node.as<double>();
    } catch (const YAML::BadConversion&) {
      ok = false;
    }
  }
  if (!ok) fail(where(file, node), key, scalar_text(node), "must be a number");
  if (!std::isfinite(v)) fail(where(file, node), key, scalar_text(node), "must be finite");
  return v;
}

bool read_negate(const fs::path& file, const YAML::Node& node) {
  if (node.IsScalar()) {
    const std::string& s = node.Scalar();
    if (s == "0" || s == "false" || s == "False" || s == "FALSE") return false;
    if (s == "1" || s == "true" || s == "True" || s == "TRUE") return true;
  }
  fail(where(file, node), "negate", scalar_text(node), "must be 0, 1, true or false");
}

std::string shortest(double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

}  // namespace

MapMetadata load_map_metadata(const fs::path& yaml_path) {
  const std::string file = yaml_path.string();
  std::error_code ec;
  if (!fs::is_regular_file(yaml_path, ec)) fail(file, "file", file, "map YAML file not found");

  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::BadFile&) {
    fail(file, "file", file, "map YAML file cannot be read");
  }
  if (!root.IsMap()) fail(file, "(document)", scalar_text(root), "a map YAML must be a mapping of keys");

  static constexpr std::array<const char*, 7> kKeys = {
      "image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"};
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    bool known = false;
    for (const char* k : kKeys) known = known || key == k;
    if (!known) {
      fail(where(file, kv.first), key, scalar_text(kv.second),
           "unknown key (allowed: image, resolution, origin, negate, occupied_thresh, free_thresh, mode)");
    }
  }

  MapMetadata m;
  const YAML::Node image = root["image"];
  if (!image) fail(file, "image", "(missing)", "required key: the image file, relative to the YAML's folder");
  if (!image.IsScalar() || image.Scalar().empty()) {
    fail(where(file, image), "image", scalar_text(image), "must be a non-empty file name");
  }
  const fs::path image_rel = image.Scalar();
  m.image = image_rel.is_absolute() ? image_rel : yaml_path.parent_path() / image_rel;

  const YAML::Node res = root["resolution"];
  if (!res) fail(file, "resolution", "(missing)", "required key: metres per cell");
  m.resolution = read_number(yaml_path, res, "resolution");
  if (!(m.resolution > 0.0)) fail(where(yaml_path, res), "resolution", scalar_text(res), "must be > 0 (m per cell)");

  const YAML::Node origin = root["origin"];
  if (!origin) fail(file, "origin", "(missing)", "required key: [x, y, yaw] of the lower-left corner");
  if (!origin.IsSequence() || origin.size() != 3) {
    std::ostringstream os;
    os << origin;
    fail(where(yaml_path, origin), "origin", os.str(), "must be a sequence of 3 numbers [x, y, yaw]");
  }
  for (std::size_t i = 0; i < 3; ++i) {
    m.origin[static_cast<Eigen::Index>(i)] = read_number(yaml_path, origin[i], "origin[" + std::to_string(i) + "]");
  }
  if (m.origin.z() != 0.0) {
    fail(where(yaml_path, origin), "origin[2]", scalar_text(origin[2]),
         "a rotated map origin (yaw != 0) is not supported; rotate the image instead");
  }

  if (const YAML::Node n = root["negate"]) m.negate = read_negate(yaml_path, n);
  if (const YAML::Node n = root["occupied_thresh"]) m.occupied_thresh = read_number(yaml_path, n, "occupied_thresh");
  if (const YAML::Node n = root["free_thresh"]) m.free_thresh = read_number(yaml_path, n, "free_thresh");
  if (const YAML::Node n = root["mode"]) {
    if (!n.IsScalar()) fail(where(yaml_path, n), "mode", scalar_text(n), "must be a string");
    m.mode = n.Scalar();
  }

  Validator v;
  v.check(m.occupied_thresh >= 0.0 && m.occupied_thresh <= 1.0, "occupied_thresh", m.occupied_thresh,
          "must be in [0, 1]");
  v.check(m.free_thresh >= 0.0 && m.free_thresh <= 1.0, "free_thresh", m.free_thresh, "must be in [0, 1]");
  v.check(m.free_thresh < m.occupied_thresh, "free_thresh", m.free_thresh,
          "must be < occupied_thresh (" + shortest(m.occupied_thresh) + ")");
  v.check(m.mode == "trinary", "mode", m.mode, "only 'trinary' is supported (not 'scale' or 'raw')");
  throw_if_invalid(v, file);
  return m;
}

OccupancyGrid load_map_server(const fs::path& yaml_path) {
  const MapMetadata m = load_map_metadata(yaml_path);
  const std::string file = yaml_path.string();
  const std::string image_file = m.image.string();

  std::error_code ec;
  if (!fs::is_regular_file(m.image, ec)) fail(file, "image", image_file, "image file not found");
  const cv::Mat img = cv::imread(image_file, cv::IMREAD_UNCHANGED);
  if (img.empty()) {
    fail(file, "image", image_file, "image cannot be decoded (corrupt, empty or unsupported format)");
  }
  if (img.depth() != CV_8U) fail(file, "image", image_file, "image must have 8-bit channels");
  const int channels = img.channels();
  if (channels != 1 && channels != 3 && channels != 4) {
    fail(file, "image", image_file, "image must be greyscale, RGB or RGBA");
  }

  OccupancyGrid grid;
  grid.geometry.resolution = m.resolution;
  grid.geometry.origin_x = m.origin.x();
  grid.geometry.origin_y = m.origin.y();
  grid.geometry.width = img.cols;
  grid.geometry.height = img.rows;
  grid.cells.assign(grid.geometry.size(), kCellUnknown);

  const int colour_channels = channels == 1 ? 1 : 3;  // alpha is ignored, as map_server does in trinary mode
  for (int row = 0; row < img.rows; ++row) {
    const std::uint8_t* px = img.ptr<std::uint8_t>(row);
    const int cy = img.rows - 1 - row;  // top image row = largest y
    for (int cx = 0; cx < img.cols; ++cx) {
      int sum = 0;
      for (int c = 0; c < colour_channels; ++c) sum += px[cx * channels + c];
      const double v = static_cast<double>(sum) / colour_channels;
      const double p = m.negate ? v / 255.0 : (255.0 - v) / 255.0;
      std::int8_t cell = kCellUnknown;
      if (p > m.occupied_thresh) {
        cell = kCellOccupied;
      } else if (p < m.free_thresh) {
        cell = kCellFree;
      }
      grid.cells[grid.geometry.index(cx, cy)] = cell;
    }
  }
  return grid;
}

void save_map_server(const OccupancyGrid& grid, const fs::path& yaml_path) {
  const GridGeometry& g = grid.geometry;
  Validator v;
  v.check(g.width > 0 && g.height > 0, "geometry.width x height",
          std::to_string(g.width) + " x " + std::to_string(g.height), "must both be > 0");
  v.check(grid.cells.size() == g.size(), "cells.size()", grid.cells.size(), "must equal width * height");
  v.check(g.resolution > 0.0 && std::isfinite(g.resolution), "geometry.resolution", g.resolution, "must be > 0");
  v.check(std::isfinite(g.origin_x) && std::isfinite(g.origin_y), "geometry.origin",
          shortest(g.origin_x) + ", " + shortest(g.origin_y), "must be finite");
  throw_if_invalid(v, "save_map_server(" + yaml_path.string() + ")");

  fs::path image_path = yaml_path;
  image_path.replace_extension(".pgm");

  std::string pgm = "P5\n" + std::to_string(g.width) + " " + std::to_string(g.height) + "\n255\n";
  const std::size_t header = pgm.size();
  pgm.resize(header + g.size());
  for (int cy = 0; cy < g.height; ++cy) {
    const std::size_t row = static_cast<std::size_t>(g.height - 1 - cy);
    for (int cx = 0; cx < g.width; ++cx) {
      const int c = grid.at(cx, cy);
      unsigned char px = 205;
      if (c >= 65) {
        px = 0;
      } else if (c >= 0 && c <= 19) {
        px = 254;
      }
      pgm[header + row * static_cast<std::size_t>(g.width) + static_cast<std::size_t>(cx)] =
          static_cast<char>(px);
    }
  }
  {
    std::ofstream out(image_path, std::ios::binary | std::ios::trunc);
    out.write(pgm.data(), static_cast<std::streamsize>(pgm.size()));
    if (!out) throw std::runtime_error("save_map_server: cannot write image '" + image_path.string() + "'");
  }
  std::ostringstream yaml;
  yaml << "image: " << image_path.filename().string() << "\n"
       << "mode: trinary\n"
       << "resolution: " << shortest(g.resolution) << "\n"
       << "origin: [" << shortest(g.origin_x) << ", " << shortest(g.origin_y) << ", 0]\n"
       << "negate: 0\n"
       << "occupied_thresh: 0.65\n"
       << "free_thresh: 0.196\n";
  std::ofstream out(yaml_path, std::ios::trunc);
  out << yaml.str();
  if (!out) throw std::runtime_error("save_map_server: cannot write '" + yaml_path.string() + "'");
}

}  // namespace carenav::hal
