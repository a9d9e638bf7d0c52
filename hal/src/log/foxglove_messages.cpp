#include "carenav/hal/log/foxglove_messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

namespace carenav::hal::foxglove {
namespace {

using nlohmann::json;

// Invalid UTF-8 in a caller's text is replaced rather than thrown about.
std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json stamp_json(TimeNs t) {
  if (t < 0) t = 0;
  return {{"sec", t / kNsPerSecond}, {"nsec", t % kNsPerSecond}};
}
json vec3(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
json yaw_quaternion(double yaw) {
  return {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(0.5 * yaw)}, {"w", std::cos(0.5 * yaw)}};
}
json pose_json(double x, double y, double z, double yaw) {
  return {{"position", vec3(x, y, z)}, {"orientation", yaw_quaternion(yaw)}};
}
json pose_json(const Pose2& p) { return pose_json(p.x, p.y, 0.0, p.yaw); }
json color_json(const Color& c) { return {{"r", c.r}, {"g", c.g}, {"b", c.b}, {"a", c.a}}; }

json entity(TimeNs stamp, std::string_view frame_id, std::string id) {
  return {{"timestamp", stamp_json(stamp)},
          {"frame_id", frame_id},
          {"id", std::move(id)},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}},
          {"frame_locked", false},
          {"metadata", json::array()},
          {"arrows", json::array()},
          {"cubes", json::array()},
          {"spheres", json::array()},
          {"cylinders", json::array()},
          {"lines", json::array()},
          {"triangles", json::array()},
          {"texts", json::array()},
          {"models", json::array()}};
}
json delete_all(TimeNs stamp) {
  return json::array({{{"timestamp", stamp_json(stamp)}, {"type", 1}, {"id", ""}}});
}
json cylinder(double x, double y, double z, double yaw, double sx, double sy, double sz, const Color& c) {
  return {{"pose", pose_json(x, y, z, yaw)},
          {"size", vec3(sx, sy, sz)},
          {"bottom_scale", 1.0},
          {"top_scale", 1.0},
          {"color", color_json(c)}};
}

/// A flat elliptic cylinder at (x, y) for the covariance [cxx cxy; cxy cyy]:
/// principal axes from the eigen-decomposition, half-axes sigma_scale · σ.
json ellipse_cylinder(double x, double y, double z, double cxx, double cxy, double cyy, double sigma_scale,
                      const Color& c) {
  Eigen::Matrix2d cov;
  cov << cxx, cxy, cxy, cyy;
  if (!cov.allFinite()) cov.setZero();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d var = eig.eigenvalues().cwiseMax(0.0);
  const Eigen::Vector2d major = eig.eigenvectors().col(1);
  const double yaw = std::atan2(major.y(), major.x());
  const double ax = 2.0 * sigma_scale * std::sqrt(var(1));
  const double ay = 2.0 * sigma_scale * std::sqrt(var(0));
  return cylinder(x, y, z, yaw, ax, ay, 0.02, c);
}

std::string grid_json(TimeNs stamp, std::string_view frame_id, const GridGeometry& g,
                      std::span<const std::uint8_t> cells) {
  if (cells.size() != g.size()) {
    throw std::invalid_argument("foxglove::grid: " + std::to_string(cells.size()) + " cells for a " +
                                std::to_string(g.width) + " x " + std::to_string(g.height) + " grid");
  }
  const json j = {{"timestamp", stamp_json(stamp)},
                  {"frame_id", frame_id},
                  {"pose", pose_json(g.origin_x, g.origin_y, 0.0, 0.0)},
                  {"column_count", g.width},
                  {"cell_size", {{"x", g.resolution}, {"y", g.resolution}}},
                  {"row_stride", g.width},
                  {"cell_stride", 1},
                  {"fields", json::array({{{"name", "value"}, {"offset", 0}, {"type", 1}}})},
                  {"data", base64_encode(cells)}};
  return dump(j);
}

}  // namespace

std::string base64_encode(std::span<const std::uint8_t> in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= in.size(); i += 3) {
    const std::uint32_t v = std::uint32_t{in[i]} << 16 | std::uint32_t{in[i + 1]} << 8 | in[i + 2];
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63u];
    out += kAlphabet[(v >> 6) & 63u];
    out += kAlphabet[v & 63u];
  }
  if (const std::size_t rest = in.size() - i; rest > 0) {
    std::uint32_t v = std::uint32_t{in[i]} << 16;
    if (rest == 2) v |= std::uint32_t{in[i + 1]} << 8;
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63u];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63u] : '=';
    out += '=';
  }
  return out;
}

std::string laser_scan(const LaserScan& scan, std::string_view frame_id, const Pose2& origin) {
  json ranges = json::array();
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    ranges.push_back(scan.valid(i) ? static_cast<double>(scan.ranges[i]) : 0.0);
  }
  const double n = scan.ranges.empty() ? 0.0 : static_cast<double>(scan.ranges.size() - 1);
  const json j = {{"timestamp", stamp_json(scan.stamp)},
                  {"frame_id", frame_id},
                  {"pose", pose_json(origin)},
                  {"start_angle", static_cast<double>(scan.angle_min)},
                  {"end_angle", static_cast<double>(scan.angle_min) + static_cast<double>(scan.angle_increment) * n},
                  {"ranges", std::move(ranges)},
                  {"intensities", json::array()}};
  return dump(j);
}

std::string frame_transform(TimeNs stamp, std::string_view parent, std::string_view child, const Pose2& X) {
  const json j = {{"timestamp", stamp_json(stamp)},
                  {"parent_frame_id", parent},
                  {"child_frame_id", child},
                  {"translation", vec3(X.x, X.y, 0.0)},
                  {"rotation", yaw_quaternion(X.yaw)}};
  return dump(j);
}

std::string pose_in_frame(TimeNs stamp, std::string_view frame_id, const Pose2& pose) {
  const json j = {{"timestamp", stamp_json(stamp)}, {"frame_id", frame_id}, {"pose", pose_json(pose)}};
  return dump(j);
}

namespace {
// The track's label, and with the tracker's standing mode its standing share ("7 standing 0.79").
std::string person_label(const PersonEstimate& p) {
  std::string s = std::to_string(p.id);
  if (p.p_standing > 0.0 && std::isfinite(p.p_standing)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " standing %.2f", std::min(1.0, p.p_standing));
    s += buf;
  }
  return s;
}
}  // namespace

std::string people_scene(TimeNs stamp, std::string_view frame_id, std::span<const PersonEstimate> people,
                         const PeopleStyle& style) {
  json entities = json::array();
  for (const auto& p : people) {
    json e = entity(stamp, frame_id, "person/" + std::to_string(p.id));
    const double x = p.p_map.x(), y = p.p_map.y();
    const double d = 2.0 * p.radius;
    e["cylinders"].push_back(cylinder(x, y, 0.5 * style.height, 0.0, d, d, style.height, style.body));
    // Covariance ellipse of the (symmetrised) 2x2 position block.
    e["cylinders"].push_back(ellipse_cylinder(x, y, 0.01, p.cov(0, 0), 0.5 * (p.cov(0, 1) + p.cov(1, 0)), p.cov(1, 1),
                                              style.sigma_scale, style.ellipse));
    e["texts"].push_back({{"pose", pose_json(x, y, style.height + 0.2, 0.0)},
                          {"billboard", true},
                          {"font_size", 14.0},
                          {"scale_invariant", true},
                          {"color", color_json(style.label)},
                          {"text", person_label(p)}});
    entities.push_back(std::move(e));
  }
  const json j = {{"deletions", delete_all(stamp)}, {"entities", std::move(entities)}};
  return dump(j);
}

std::string gaussians_scene(TimeNs stamp, std::string_view frame_id, std::string_view entity_id,
                            std::span<const GaussianMarker> markers, const MarkerStyle& style) {
  json e = entity(stamp, frame_id, std::string(entity_id));
  const double d = style.point_diameter;
  for (const auto& m : markers) {
    e["spheres"].push_back(
        {{"pose", pose_json(m.x, m.y, style.point_z, 0.0)}, {"size", vec3(d, d, d)}, {"color", color_json(style.point)}});
    if (style.ellipses) {
      e["cylinders"].push_back(ellipse_cylinder(m.x, m.y, 0.01, m.cxx, m.cxy, m.cyy, style.sigma_scale, style.ellipse));
    }
  }
  const json j = {{"deletions", delete_all(stamp)}, {"entities", json::array({std::move(e)})}};
  return dump(j);
}

std::string paths_scene(TimeNs stamp, std::string_view frame_id, std::span<const ScenePath> paths, bool replace_all) {
  json entities = json::array();
  for (const auto& path : paths) {
    json e = entity(stamp, frame_id, path.id);
    json points = json::array();
    for (const auto& q : path.points) points.push_back({{"x", q.x()}, {"y", q.y()}, {"z", 0.0}});
    e["lines"].push_back({{"type", 0},
                          {"pose", pose_json(Pose2{})},
                          {"thickness", path.thickness},
                          {"scale_invariant", false},
                          {"points", std::move(points)},
                          {"color", color_json(path.color)},
                          {"colors", json::array()},
                          {"indices", json::array()}});
    entities.push_back(std::move(e));
  }
  const json j = {{"deletions", replace_all ? delete_all(stamp) : json::array()}, {"entities", std::move(entities)}};
  return dump(j);
}

std::string grid(TimeNs stamp, std::string_view frame_id, const GridGeometry& geometry,
                 std::span<const std::uint8_t> cells) {
  return grid_json(stamp, frame_id, geometry, cells);
}

std::string occupancy_grid(TimeNs stamp, std::string_view frame_id, const OccupancyGrid& map) {
  std::vector<std::uint8_t> cells(map.cells.size());
  std::transform(map.cells.begin(), map.cells.end(), cells.begin(), [](std::int8_t v) {
    return v < 0 ? std::uint8_t{255} : static_cast<std::uint8_t>(std::min<int>(v, 100));
  });
  return grid_json(stamp, frame_id, map.geometry, cells);
}

std::string navigation_function_grid(TimeNs stamp, std::string_view frame_id, const GridGeometry& geometry,
                                     std::span<const double> values, double max_value) {
  if (!(max_value > 0.0)) throw std::invalid_argument("foxglove::navigation_function_grid: max_value must be > 0");
  std::vector<std::uint8_t> cells(values.size());
  std::transform(values.begin(), values.end(), cells.begin(), [&](double v) {
    if (!std::isfinite(v)) return std::uint8_t{255};
    return static_cast<std::uint8_t>(std::lround(std::clamp(v / max_value, 0.0, 1.0) * 254.0));
  });
  return grid_json(stamp, frame_id, geometry, cells);
}

std::string raw_image(TimeNs stamp, std::string_view frame_id, std::uint32_t width, std::uint32_t height,
                      std::string_view encoding, std::uint32_t step, std::span<const std::uint8_t> data) {
  const json j = {{"timestamp", stamp_json(stamp)},
                  {"frame_id", frame_id},
                  {"width", width},
                  {"height", height},
                  {"encoding", encoding},
                  {"step", step},
                  {"data", base64_encode(data)}};
  return dump(j);
}

std::string log_entry(TimeNs stamp, LogLevel level, std::string_view message, std::string_view name,
                      std::string_view file, std::uint32_t line) {
  const json j = {{"timestamp", stamp_json(stamp)},
                  {"level", static_cast<int>(level)},
                  {"message", message},
                  {"name", name},
                  {"file", file},
                  {"line", line}};
  return dump(j);
}

}  // namespace carenav::hal::foxglove
