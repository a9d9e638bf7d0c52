#pragma once
// JSON messages for the Foxglove schemas of foxglove_schemas.hpp, from carenav's
// types. Each returns the serialised JSON (the MCAP message bytes). Times become
// {sec, nsec} (negative times are clamped to 0); 2-D poses lie in z = 0 with a yaw
// quaternion. Not real-time safe (they allocate): call them on the log writer thread.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/time.hpp"

namespace carenav::hal::foxglove {

struct Color {
  double r = 1.0, g = 1.0, b = 1.0, a = 1.0;  ///< 0..1
};

/// foxglove.LaserScan in `frame_id` (the scan's origin at `origin`, default the
/// frame's origin). Beams that are not valid() (NaN, inf, out of range) are written
/// as 0: JSON has no NaN or infinity.
std::string laser_scan(const LaserScan& scan, std::string_view frame_id = "laser", const Pose2& origin = {});

/// foxglove.FrameTransform parent → child (e.g. "map" → "base_link" with X_map_base).
std::string frame_transform(TimeNs stamp, std::string_view parent, std::string_view child, const Pose2& X_parent_child);

/// foxglove.PoseInFrame.
std::string pose_in_frame(TimeNs stamp, std::string_view frame_id, const Pose2& pose);

struct PeopleStyle {
  double height = 1.7;         ///< m, body cylinder height
  double sigma_scale = 2.0;    ///< ellipse half-axes = sigma_scale · standard deviations
  Color body{0.2, 0.5, 1.0, 0.6};
  Color ellipse{1.0, 0.6, 0.1, 0.35};
  Color label{1.0, 1.0, 1.0, 1.0};
};

/// foxglove.SceneUpdate for a set of people: it first deletes all entities on the
/// topic (people who left vanish), then per person an entity "person/<id>" with a
/// body cylinder (radius), a flat elliptic cylinder for the 2×2 position covariance
/// (top-left block of cov) and a text label "<id>".
std::string people_scene(TimeNs stamp, std::string_view frame_id, std::span<const PersonEstimate> people,
                         const PeopleStyle& style = {});

/// A 2-D Gaussian to draw: a mean and its position covariance (a detection, a
/// cluster centre).
struct GaussianMarker {
  double x = 0.0, y = 0.0;                  ///< m
  double cxx = 0.0, cxy = 0.0, cyy = 0.0;   ///< m²
};

struct MarkerStyle {
  double point_diameter = 0.08;  ///< m, sphere at each mean
  double point_z = 0.1;          ///< m, height of the spheres above the floor
  bool ellipses = true;          ///< also a flat ellipse per marker (sigma_scale standard deviations)
  double sigma_scale = 2.0;
  Color point{0.1, 0.9, 0.3, 0.9};
  Color ellipse{0.1, 0.9, 0.3, 0.3};
};

/// foxglove.SceneUpdate with one entity `entity_id` holding a sphere per marker
/// and, with style.ellipses, a flat elliptic cylinder for its covariance; it
/// first deletes every entity on the topic (an empty set clears the view).
std::string gaussians_scene(TimeNs stamp, std::string_view frame_id, std::string_view entity_id,
                            std::span<const GaussianMarker> markers, const MarkerStyle& style = {});

struct ScenePath {
  std::string id;                       ///< entity id, e.g. "global_path", "dwa/best"
  std::vector<Eigen::Vector2d> points;  ///< m, in the scene's frame
  Color color;
  double thickness = 0.03;  ///< m
};

/// foxglove.SceneUpdate with one entity per path, each a LINE_STRIP. With
/// `replace_all` the update first deletes every entity on the topic.
std::string paths_scene(TimeNs stamp, std::string_view frame_id, std::span<const ScenePath> paths,
                        bool replace_all = true);

/// foxglove.Grid with one UINT8 field "value" per cell (row-major, row 0 at the
/// smallest y, as in carenav::GridGeometry); data is base64. Throws
/// std::invalid_argument when cells.size() != geometry.size().
std::string grid(TimeNs stamp, std::string_view frame_id, const GridGeometry& geometry,
                 std::span<const std::uint8_t> cells);

/// Occupancy grid as foxglove.Grid: free 0, occupied 100, unknown (-1) → 255.
std::string occupancy_grid(TimeNs stamp, std::string_view frame_id, const OccupancyGrid& map);

/// Navigation function (or any cost field) as foxglove.Grid: value / max_value
/// scaled to 0..254, values beyond max_value clamp to 254, infinite or NaN
/// (unreachable) → 255. max_value must be > 0.
std::string navigation_function_grid(TimeNs stamp, std::string_view frame_id, const GridGeometry& geometry,
                                     std::span<const double> values, double max_value);

/// foxglove.RawImage (data is base64).
std::string raw_image(TimeNs stamp, std::string_view frame_id, std::uint32_t width, std::uint32_t height,
                      std::string_view encoding, std::uint32_t step, std::span<const std::uint8_t> data);

enum class LogLevel : int { kUnknown = 0, kDebug = 1, kInfo = 2, kWarning = 3, kError = 4, kFatal = 5 };

/// foxglove.Log for an event.
std::string log_entry(TimeNs stamp, LogLevel level, std::string_view message, std::string_view name = "carenav",
                      std::string_view file = "", std::uint32_t line = 0);

/// RFC 4648 base64 (with padding), as Foxglove's `contentEncoding: base64` fields expect.
std::string base64_encode(std::span<const std::uint8_t> bytes);

}  // namespace carenav::hal::foxglove
