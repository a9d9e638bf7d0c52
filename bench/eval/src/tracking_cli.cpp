#include "carenav/eval/tracking_cli.hpp"

#include "carenav/eval/cli_parse.hpp"

namespace carenav::eval {
bool parse_scan_span(const std::string& s, std::size_t& first, std::size_t& last) {
  const std::size_t colon = s.find(':');
  if (colon == std::string::npos) return false;
  std::size_t a = 0, b = 0;
  if (!parse_number(s.substr(0, colon), a) || !parse_number(s.substr(colon + 1), b) || a > b) return false;
  first = a;
  last = b;
  return true;
}

bool parse_sector(const std::string& s, TrackingEvalOptions& o) {
  if (s == "benchmark" || s == "all") {
    o.sector = s == "all" ? TrackingEvalOptions::Sector::kAll : TrackingEvalOptions::Sector::kBenchmark;
    return true;
  }
  const std::size_t colon = s.find(':', 1);
  double a = 0.0, b = 0.0;
  if (colon == std::string::npos || !parse_number(s.substr(0, colon), a) || !parse_number(s.substr(colon + 1), b) ||
      !(a < b) || a < -180.0 || b > 180.0)
    return false;
  o.sector = TrackingEvalOptions::Sector::kGiven;
  o.sector_deg = {a, b};
  return true;
}

std::string tracking_usage() {
  return "usage: carenav-eval tracking [options]\n"
         "Runs the laser people trackers on recorded data set folders (README: tracking evaluation) and\n"
         "writes tracking.json, tracking.md and PNG plots.\n"
         "  --data DIR...       data set folders (default: <data>/laser/general_tracking_moving_1); a missing\n"
         "                      folder is skipped with a message\n"
         "  --tracker NAME...   phd_legs_clusters, phd_legs, nn_kalman (default: all three)\n"
         "  --config FILE       tracker YAML for every data set (default: config/tracking/<data set>.yaml\n"
         "                      when it exists, else the built-in defaults)\n"
         "  --scans FROM:TO     score only the annotated scans FROM..TO (0-based rows of scans.csv,\n"
         "                      inclusive; the trackers still run over every scan), e.g. a held-out half\n"
         "  --sector S          bearings scored, laser frame: benchmark (default: the window the data set's\n"
         "                      leg_tracker_benchmarks launch file scores, -80:12 deg for\n"
         "                      general_tracking_moving_*, else all), all, or MIN:MAX in degrees\n"
         "  --every-scan        score every scan, not only the annotated ones (tracks in a scan nobody\n"
         "                      annotated are false positives), as clear_mot.py does\n"
         "  --out DIR           output folder (default out/tracking)\n"
         "  --trace             also write trace_<data set>_<tracker>.csv in --out: per scan, the\n"
         "                      annotations, leg detections, clusters, PHD components and tracks in the\n"
         "                      laser frame (for reading why an annotation was missed)\n"
         "  --quiet             no table on stdout\n"
         "  --help              this text\n"
         "Exit status: 0 evaluated (or every data set skipped), 2 usage, data set or configuration error,\n"
         "1 other failure.\n";
}

std::optional<TrackingCommand> parse_tracking_args(const std::vector<std::string>& args,
                                                   const std::filesystem::path& default_data,
                                                   const std::filesystem::path& config_dir, std::string& error) {
  TrackingCommand c;
  c.config_dir = config_dir;
  bool trackers_given = false;
  auto more = [&](std::size_t i) { return i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0; };
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      c.help = true;
    } else if (a == "--quiet") {
      c.quiet = true;
    } else if (a == "--every-scan") {
      c.options.every_scan = true;
    } else if (a == "--trace") {
      c.trace = true;
    } else if (a == "--data") {
      if (!more(i)) {
        error = "--data: needs a folder";
        return std::nullopt;
      }
      while (more(i)) c.data.emplace_back(args[++i]);
    } else if (a == "--tracker") {
      if (!more(i)) {
        error = "--tracker: needs a name";
        return std::nullopt;
      }
      if (!trackers_given) c.options.trackers.clear();
      trackers_given = true;
      while (more(i)) {
        const std::string& n = args[++i];
        std::size_t at = 0;
        while (at <= n.size()) {
          const std::size_t comma = std::min(n.find(',', at), n.size());
          TrackerMode m{};
          const std::string name = n.substr(at, comma - at);
          if (!estimation::people::parse_tracker_mode(name, m)) {
            error = "--tracker " + name + ": must be phd_legs_clusters, phd_legs or nn_kalman";
            return std::nullopt;
          }
          c.options.trackers.push_back(m);
          at = comma + 1;
        }
      }
    } else if (a == "--config") {
      if (!more(i)) {
        error = "--config: needs a file";
        return std::nullopt;
      }
      c.config = args[++i];
    } else if (a == "--scans") {
      if (!more(i) || !parse_scan_span(args[i + 1], c.options.score_first, c.options.score_last)) {
        error = "--scans: needs FROM:TO, two scan indices with FROM <= TO";
        return std::nullopt;
      }
      ++i;
    } else if (a == "--sector") {
      if (!more(i) || !parse_sector(args[i + 1], c.options)) {
        error = "--sector: needs benchmark, all or MIN:MAX (degrees, -180 <= MIN < MAX <= 180)";
        return std::nullopt;
      }
      ++i;
    } else if (a == "--out") {
      if (!more(i)) {
        error = "--out: needs a folder";
        return std::nullopt;
      }
      c.out = args[++i];
    } else {
      error = a + ": unknown option";
      return std::nullopt;
    }
  }
  if (c.data.empty()) c.data.push_back(default_data);
  return c;
}

std::filesystem::path tracking_config_for(const std::string& name, const std::filesystem::path& explicit_config,
                                          const std::filesystem::path& config_dir) {
  if (!explicit_config.empty()) return explicit_config;
  const auto p = config_dir / (name + ".yaml");
  return std::filesystem::is_regular_file(p) ? p : std::filesystem::path{};
}

}  // namespace carenav::eval
