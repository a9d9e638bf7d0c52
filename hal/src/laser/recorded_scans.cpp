#include "carenav/hal/laser/recorded_scans.hpp"

#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numbers>
#include <string>

#include "carenav/core/validation.hpp"

namespace carenav::hal::laser {
namespace {

class GzLines {
 public:
  explicit GzLines(const std::filesystem::path& p) : f_(gzopen(p.c_str(), "rb")) {}
  ~GzLines() {
    if (f_ != nullptr) gzclose(f_);
  }
  GzLines(const GzLines&) = delete;
  GzLines& operator=(const GzLines&) = delete;
  bool ok() const { return f_ != nullptr; }
  /// Next line without its LF (and CR); false at the end.
  bool next(std::string& line) {
    line.clear();
    char buf[8192];
    bool any = false;
    while (gzgets(f_, buf, sizeof buf) != nullptr) {
      any = true;
      line.append(buf);
      if (!line.empty() && line.back() == '\n') break;
    }
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    return any;
  }

 private:
  gzFile f_;
};

[[noreturn]] void fail(const std::filesystem::path& file, std::size_t line, const std::string& what) {
  throw ConfigError(file.string() + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

ScipGeometry RecordedScans::geometry() const {
  if (!(angle_increment > 0.0)) throw ConfigError("recorded scans: angle_increment must be > 0");
  const double ares = 2.0 * std::numbers::pi / angle_increment;
  if (std::abs(ares - std::round(ares)) > 1e-3 * ares)
    throw ConfigError("recorded scans: 2*pi / angle_increment = " + std::to_string(ares) +
                      ": must be a whole number of steps per turn for SCIP");
  ScipGeometry g;
  g.ares = static_cast<int>(std::lround(ares));
  g.amin = 0;
  g.amax = static_cast<int>(beams) - 1;
  g.afrt = static_cast<int>(std::lround(-angle_min / angle_increment));
  g.dmin_mm = static_cast<int>(std::lround(range_min * 1000.0));
  g.dmax_mm = static_cast<int>(std::lround(range_max * 1000.0));
  g.scan_rpm = static_cast<int>(std::lround(60.0 / scan_time));
  Validator v;
  g.validate(v);
  throw_if_invalid(v, "recorded scans geometry");
  return g;
}

RecordedScans load_recorded_scans(const std::filesystem::path& file) {
  GzLines in(file);
  if (!in.ok() || !std::filesystem::is_regular_file(file)) fail(file, 0, "cannot open");
  RecordedScans r;
  std::map<std::string, std::string> meta;
  std::string line;
  std::size_t line_no = 0;
  bool header = false;
  while (in.next(line)) {
    ++line_no;
    if (line.empty()) continue;
    if (line[0] == '#') {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos && colon > 2) {
        const std::string key = line.substr(2, colon - 2);
        std::size_t v = colon + 1;
        while (v < line.size() && line[v] == ' ') ++v;
        meta.emplace(key, line.substr(v));
      }
      continue;
    }
    if (!header) {
      if (!line.starts_with("t_s,stamp_s,r0")) fail(file, line_no, "expected the column header t_s,stamp_s,r0,...");
      header = true;
      auto number = [&](const char* key, double& out) {
        const auto it = meta.find(key);
        if (it == meta.end()) fail(file, line_no, std::string("missing header key '# ") + key + ":'");
        char* end = nullptr;
        out = std::strtod(it->second.c_str(), &end);
        if (end == it->second.c_str() || !std::isfinite(out)) fail(file, line_no, std::string("bad value of ") + key);
      };
      double n = 0.0;
      number("num_ranges", n);
      number("angle_min", r.angle_min);
      number("angle_increment", r.angle_increment);
      number("range_min", r.range_min);
      number("range_max", r.range_max);
      number("scan_time", r.scan_time);
      if (n < 1.0 || n > 10000.0) fail(file, line_no, "num_ranges must be in 1..10000");
      if (!(r.scan_time > 0.0)) fail(file, line_no, "scan_time must be > 0");
      r.beams = static_cast<std::size_t>(n);
      continue;
    }
    const char* p = line.c_str();
    char* end = nullptr;
    errno = 0;
    const double t = std::strtod(p, &end);
    if (end == p || *end != ',') fail(file, line_no, "bad t_s");
    p = end + 1;
    (void)std::strtod(p, &end);  // stamp_s
    if (end == p || *end != ',') fail(file, line_no, "bad stamp_s");
    p = end + 1;
    for (std::size_t i = 0; i < r.beams; ++i) {
      const float v = std::strtof(p, &end);
      if (end == p) fail(file, line_no, "bad range r" + std::to_string(i));
      r.ranges.push_back(v);
      const bool last = i + 1 == r.beams;
      if (last ? *end != '\0' : *end != ',') fail(file, line_no, "expected " + std::to_string(r.beams) + " ranges");
      p = end + 1;
    }
    r.t_s.push_back(t);
  }
  if (!header) fail(file, line_no, "no column header");
  if (r.t_s.empty()) fail(file, line_no, "no scans");
  return r;
}

}  // namespace carenav::hal::laser
