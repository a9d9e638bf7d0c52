#include "carenav/eval/tracking_dataset.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numbers>
#include <set>

#include "carenav/core/validation.hpp"
#include "carenav/hal/map/map_file.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;

/// Lines of a plain or gzip file (zlib reads both).
class Lines {
 public:
  explicit Lines(const fs::path& p) : f_(gzopen(p.c_str(), "rb")) {}
  ~Lines() {
    if (f_ != nullptr) gzclose(f_);
  }
  Lines(const Lines&) = delete;
  Lines& operator=(const Lines&) = delete;
  bool ok() const { return f_ != nullptr; }
  bool next(std::string& line) {
    line.clear();
    char buf[16384];
    bool any = false;
    while (gzgets(f_, buf, sizeof buf) != nullptr) {
      any = true;
      line.append(buf);
      if (line.back() == '\n') break;
    }
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (any) ++number_;
    return any;
  }
  std::size_t number() const { return number_; }

 private:
  gzFile f_;
  std::size_t number_ = 0;
};

[[noreturn]] void fail(const fs::path& file, std::size_t line, const std::string& what) {
  throw ConfigError(file.string() + ":" + std::to_string(line) + ": " + what);
}

std::string strip_slash(std::string s) {
  while (!s.empty() && s.front() == '/') s.erase(s.begin());
  return s;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (true) {
    const std::size_t k = s.find(sep, at);
    out.push_back(s.substr(at, k == std::string::npos ? std::string::npos : k - at));
    if (k == std::string::npos) return out;
    at = k + 1;
  }
}

std::vector<std::string> split_ws(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

/// A finite number, the whole field.
bool parse_finite(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}

/// Reads a CSV: comments skipped, the first other line must be `header`; calls
/// row(fields, line) for each data row with exactly the header's column count.
template <class Row>
void read_csv(const fs::path& file, const std::string& header, Row&& row) {
  Lines in(file);
  if (!in.ok() || !fs::is_regular_file(file)) fail(file, 0, "cannot open");
  const std::size_t columns = split(header, ',').size();
  std::string line;
  bool have_header = false;
  while (in.next(line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!have_header) {
      if (line != header) fail(file, in.number(), "expected the column header " + header);
      have_header = true;
      continue;
    }
    const auto f = split(line, ',');
    if (f.size() != columns)
      fail(file, in.number(), std::to_string(f.size()) + " columns, expected " + std::to_string(columns));
    row(f, in.number());
  }
  if (!have_header) fail(file, in.number(), "no column header " + header);
}

void read_geometry(const fs::path& file, TrackingDataset& d) {
  Lines in(file);
  if (!in.ok() || !fs::is_regular_file(file)) fail(file, 0, "cannot open");
  std::map<std::string, std::pair<std::string, std::size_t>> kv;
  std::string line;
  while (in.next(line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) fail(file, in.number(), "expected 'key: value'");
    std::string value = line.substr(colon + 1);
    while (!value.empty() && value.front() == ' ') value.erase(value.begin());
    kv[line.substr(0, colon)] = {value, in.number()};
  }
  auto get = [&](const char* key) -> const std::pair<std::string, std::size_t>& {
    const auto it = kv.find(key);
    if (it == kv.end()) fail(file, in.number(), std::string("missing key ") + key);
    return it->second;
  };
  auto number = [&](const char* key, double& out) {
    const auto& [v, ln] = get(key);
    if (!parse_finite(v, out)) fail(file, ln, std::string(key) + " = '" + v + "': not a finite number");
  };
  d.laser_frame = strip_slash(get("frame_id").first);
  if (d.laser_frame.empty()) fail(file, get("frame_id").second, "frame_id is empty");
  double n = 0.0;
  number("num_ranges", n);
  if (n < 1.0 || n > 65536.0 || n != std::floor(n))
    fail(file, get("num_ranges").second, "num_ranges must be a whole number in [1, 65536]");
  d.beams = static_cast<std::size_t>(n);
  number("angle_min", d.angle_min);
  number("angle_increment", d.angle_increment);
  number("range_min", d.range_min);
  number("range_max", d.range_max);
  number("scan_time", d.scan_time);
  if (d.angle_increment == 0.0 || std::abs(d.angle_increment) * static_cast<double>(d.beams) > 2.0 * std::numbers::pi + 1e-6)
    fail(file, get("angle_increment").second, "angle_increment must be non-zero and the beams must fit in one turn");
  if (!(d.range_max > d.range_min) || d.range_min < 0.0)
    fail(file, get("range_max").second, "need 0 <= range_min < range_max");
  if (!(d.scan_time > 0.0)) fail(file, get("scan_time").second, "scan_time must be > 0");
  if (kv.contains("angle_max")) {
    double amax = 0.0;
    number("angle_max", amax);
    const double expect = d.angle_min + d.angle_increment * static_cast<double>(d.beams - 1);
    if (std::abs(amax - expect) > 0.5 * std::abs(d.angle_increment))
      fail(file, get("angle_max").second,
           "angle_max disagrees with angle_min + (num_ranges - 1) * angle_increment = " + std::to_string(expect));
  }
}

void read_scans(const fs::path& file, TrackingDataset& d) {
  Lines in(file);
  if (!in.ok() || !fs::is_regular_file(file)) fail(file, 0, "cannot open");
  std::string line;
  bool header = false;
  while (in.next(line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      // A geometry comment in the scans file must agree with scan_geometry.txt.
      if (line.starts_with("# num_ranges:")) {
        double n = 0.0;
        std::string v = line.substr(13);
        while (!v.empty() && v.front() == ' ') v.erase(v.begin());
        if (!parse_finite(v, n) || n != static_cast<double>(d.beams))
          fail(file, in.number(), "num_ranges " + v + " differs from scan_geometry.txt (" + std::to_string(d.beams) + ")");
      }
      continue;
    }
    if (!header) {
      if (!line.starts_with("t_s,stamp_s,r0")) fail(file, in.number(), "expected the column header t_s,stamp_s,r0,...");
      const std::size_t cols = split(line, ',').size();
      if (cols != d.beams + 2)
        fail(file, in.number(),
             "header has " + std::to_string(cols - 2) + " range columns, scan_geometry.txt num_ranges = " +
                 std::to_string(d.beams));
      header = true;
      continue;
    }
    const char* p = line.c_str();
    char* end = nullptr;
    const double t = std::strtod(p, &end);
    if (end == p || *end != ',' || !std::isfinite(t)) fail(file, in.number(), "bad t_s");
    p = end + 1;
    const double stamp = std::strtod(p, &end);
    if (end == p || *end != ',' || !std::isfinite(stamp)) fail(file, in.number(), "bad stamp_s");
    p = end + 1;
    std::size_t count = 0;
    while (true) {
      const float v = std::strtof(p, &end);
      if (end == p) fail(file, in.number(), "bad range r" + std::to_string(count));
      if (count < d.beams) d.ranges.push_back(v);
      ++count;
      if (*end == '\0') break;
      if (*end != ',') fail(file, in.number(), "bad range r" + std::to_string(count - 1));
      p = end + 1;
    }
    if (count != d.beams)
      fail(file, in.number(),
           std::to_string(count) + " ranges, scan_geometry.txt num_ranges = " + std::to_string(d.beams));
    if (!d.scan_stamp.empty() && !(stamp > d.scan_stamp.back()))
      fail(file, in.number(), "stamp_s " + std::to_string(stamp) + " not after the previous scan's");
    d.scan_t.push_back(t);
    d.scan_stamp.push_back(stamp);
  }
  if (!header) fail(file, in.number(), "no column header");
  if (d.scan_t.empty()) fail(file, in.number(), "no scans");
}

void read_odom(const fs::path& file, TrackingDataset& d) {
  read_csv(file, "t_s,stamp_s,x,y,yaw,vx,wz", [&](const std::vector<std::string>& f, std::size_t ln) {
    double v[7];
    static const char* names[] = {"t_s", "stamp_s", "x", "y", "yaw", "vx", "wz"};
    for (std::size_t i = 0; i < 7; ++i)
      if (!parse_finite(f[i], v[i])) fail(file, ln, std::string(names[i]) + " = '" + f[i] + "': not a finite number");
    if (!d.odom.empty() && !(v[1] > d.odom.back().stamp))
      fail(file, ln, "stamp_s " + f[1] + " not after the previous row's");
    d.odom.push_back({v[1], Pose2{v[2], v[3], wrap_angle(v[4])}});
  });
  if (d.odom.empty()) fail(file, 0, "no odometry rows");
}

void read_frames(const fs::path& file, TrackingDataset& d, bool& map_registered) {
  Lines in(file);
  if (!in.ok()) fail(file, 0, "cannot open");
  std::string line;
  bool header = false;
  while (in.next(line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto f = split_ws(line);
    if (!header) {
      if (f.size() != 12 || f[0] != "parent" || f[1] != "child")
        fail(file, in.number(), "expected the header 'parent child x y z qx qy qz qw roll pitch yaw'");
      header = true;
      continue;
    }
    if (f.size() != 12) fail(file, in.number(), std::to_string(f.size()) + " fields, expected 12");
    double v[10];
    for (std::size_t i = 0; i < 10; ++i)
      if (!parse_finite(f[i + 2], v[i])) fail(file, in.number(), "'" + f[i + 2] + "': not a finite number");
    const std::string parent = strip_slash(f[0]), child = strip_slash(f[1]);
    // Planar use: yaw column; a tilted laser would need the full rotation.
    if (std::abs(v[7]) > 1e-3 || std::abs(v[8]) > 1e-3) {
      if (parent == "base_link" && child == d.laser_frame) fail(file, in.number(), "the laser mount is not level");
      continue;
    }
    const Pose2 X{v[0], v[1], wrap_angle(v[9])};
    if (parent == "base_link" && child == d.laser_frame) {
      d.X_base_laser = X;
      d.has_mount = true;
    } else if (parent == "map" && child == "odom") {
      d.X_odom_map = X.inverse();
      map_registered = true;
    }
  }
  // Only comments (a recording without any transform): nothing to read.
  if (!header) d.notes.push_back(file.filename().string() + ": no transforms (comments only)");
}

void read_people(const fs::path& file, TrackingDataset& d) {
  std::set<std::pair<std::size_t, std::int64_t>> seen;
  read_csv(file, "t_s,id,x,y,frame,scan_index", [&](const std::vector<std::string>& f, std::size_t ln) {
    double t = 0.0, id = 0.0, x = 0.0, y = 0.0, idx = 0.0;
    if (!parse_finite(f[0], t)) fail(file, ln, "t_s = '" + f[0] + "': not a finite number");
    if (!parse_finite(f[1], id) || id != std::floor(id)) fail(file, ln, "id = '" + f[1] + "': not an integer");
    if (!parse_finite(f[2], x)) fail(file, ln, "x = '" + f[2] + "': not a finite number");
    if (!parse_finite(f[3], y)) fail(file, ln, "y = '" + f[3] + "': not a finite number");
    if (strip_slash(f[4]) != d.laser_frame)
      fail(file, ln, "frame '" + f[4] + "' unknown: annotations must be in the laser frame '" + d.laser_frame + "'");
    if (!parse_finite(f[5], idx) || idx != std::floor(idx) || idx < 0.0 || idx >= static_cast<double>(d.size()))
      fail(file, ln, "scan_index = '" + f[5] + "': must be a scan row in [0, " + std::to_string(d.size()) + ")");
    TrackingAnnotation a{static_cast<std::int64_t>(id), x, y, static_cast<std::size_t>(idx)};
    if (!seen.insert({a.scan, a.id}).second)
      fail(file, ln, "id " + f[1] + " appears twice in scan " + f[5]);
    d.people.push_back(a);
  });
  std::stable_sort(d.people.begin(), d.people.end(),
                   [](const TrackingAnnotation& a, const TrackingAnnotation& b) { return a.scan < b.scan; });
}

void read_annotated(const fs::path& file, TrackingDataset& d) {
  read_csv(file, "scan_index", [&](const std::vector<std::string>& f, std::size_t ln) {
    double idx = 0.0;
    if (!parse_finite(f[0], idx) || idx != std::floor(idx) || idx < 0.0 || idx >= static_cast<double>(d.size()))
      fail(file, ln, "scan_index = '" + f[0] + "': must be a scan row in [0, " + std::to_string(d.size()) + ")");
    d.annotated_scans.push_back(static_cast<std::size_t>(idx));
  });
}

}  // namespace

std::optional<fs::path> find_csv(const fs::path& dir, const std::string& stem) {
  for (const char* ext : {".csv.gz", ".csv"}) {
    const fs::path p = dir / (stem + ext);
    if (fs::is_regular_file(p)) return p;
  }
  return std::nullopt;
}

std::optional<Pose2> TrackingDataset::odom_at(double stamp, double tolerance) const {
  if (odom.empty()) return std::nullopt;
  if (stamp < odom.front().stamp - tolerance || stamp > odom.back().stamp + tolerance) return std::nullopt;
  if (stamp <= odom.front().stamp) return odom.front().X_odom_base;
  if (stamp >= odom.back().stamp) return odom.back().X_odom_base;
  const auto it = std::upper_bound(odom.begin(), odom.end(), stamp,
                                   [](double s, const TrackingOdomSample& o) { return s < o.stamp; });
  const TrackingOdomSample& b = *it;
  const TrackingOdomSample& a = *(it - 1);
  const double u = (stamp - a.stamp) / (b.stamp - a.stamp);
  const Pose2 &A = a.X_odom_base, &B = b.X_odom_base;
  return Pose2{A.x + u * (B.x - A.x), A.y + u * (B.y - A.y), wrap_angle(A.yaw + u * wrap_angle(B.yaw - A.yaw))};
}

std::size_t TrackingDataset::person_ids() const {
  std::set<std::int64_t> ids;
  for (const auto& p : people) ids.insert(p.id);
  return ids.size();
}

TrackingDataset load_tracking_dataset(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw ConfigError(dir.string() + ": not a data set folder");
  TrackingDataset d;
  d.dir = dir;
  d.name = fs::absolute(dir).lexically_normal().filename().string();
  if (d.name.empty()) d.name = fs::absolute(dir).lexically_normal().parent_path().filename().string();
  read_geometry(dir / "scan_geometry.txt", d);
  const auto scans = find_csv(dir, "scans");
  if (!scans) throw ConfigError((dir / "scans.csv").string() + ":0: missing (required, or scans.csv.gz)");
  read_scans(*scans, d);
  bool map_registered = false;
  if (const auto odom = find_csv(dir, "odom")) read_odom(*odom, d);
  else d.notes.push_back("no odometry: tracking in the laser frame");
  if (fs::is_regular_file(dir / "frames.txt")) read_frames(dir / "frames.txt", d, map_registered);
  if (!d.has_mount) d.notes.push_back("no base_link -> " + d.laser_frame + " in frames.txt: laser at the base origin");
  if (const auto gt = find_csv(dir, "people_gt")) read_people(*gt, d);
  else d.notes.push_back("no people_gt.csv: nothing to score");
  if (const auto ann = find_csv(dir, "annotated_scans")) {
    read_annotated(*ann, d);
    d.annotated_list_given = true;
    std::sort(d.annotated_scans.begin(), d.annotated_scans.end());
    d.annotated_scans.erase(std::unique(d.annotated_scans.begin(), d.annotated_scans.end()), d.annotated_scans.end());
    for (const auto& p : d.people)
      if (!std::binary_search(d.annotated_scans.begin(), d.annotated_scans.end(), p.scan))
        throw ConfigError(ann->string() + ":0: scan " + std::to_string(p.scan) +
                          " has people_gt rows but is not listed as annotated");
  } else {
    for (const auto& p : d.people) d.annotated_scans.push_back(p.scan);
    d.annotated_scans.erase(std::unique(d.annotated_scans.begin(), d.annotated_scans.end()), d.annotated_scans.end());
  }
  std::vector<fs::path> yamls;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".yaml") yamls.push_back(e.path());
  std::sort(yamls.begin(), yamls.end());
  if (yamls.size() > 1) throw ConfigError(dir.string() + ": more than one map (*.yaml); keep one");
  if (!yamls.empty()) {
    d.map_file = yamls.front();
    if (map_registered && d.has_odom()) d.map = hal::load_map_server(d.map_file);
    else d.notes.push_back(d.map_file.filename().string() + " not registered (no map -> odom in frames.txt): not used");
  }
  return d;
}

}  // namespace carenav::eval
