#include "carenav/rt/cli.hpp"

#include <charconv>
#include <cmath>

namespace carenav::rt {

std::string usage_text() {
  return "usage: carenav --config FILE [--seed N] [--duration S] [--summary FILE.json] [--log FILE.mcap]\n"
         "                     [--realtime | --fast] [--quiet]\n"
         "       carenav --replay FILE.mcap [--config FILE]\n"
         "       carenav --help | --version\n"
         "\n"
         "Runs the carenav navigation controller. With a simulation configuration\n"
         "(config/sim.yaml) it drives the embedded simulator.\n"
         "\n"
         "  --config FILE      YAML configuration (required)\n"
         "  --seed N           overrides `seed` (simulation noise and people)\n"
         "  --duration S       overrides `duration_s`: seconds before the run ends\n"
         "  --summary FILE     writes the JSON summary there and a PNG of the run next to it\n"
         "  --realtime         stage threads on the monotonic clock, paced at wall-clock speed\n"
         "  --fast             deterministic scheduler on a virtual clock, as fast as possible (default)\n"
         "  --quiet            no status lines, only the final report\n"
         "  --log FILE.mcap    records the run (scans, poses, plans, people, costmap, events, commands)\n"
         "                     for Foxglove Studio and for --replay\n"
         "  --replay FILE.mcap feeds a log's recorded sensor inputs through estimation and planning on\n"
         "                     the virtual clock and compares the commands with the recorded ones\n"
         "                     (exit 0 identical, 1 mismatch or damaged log); the configuration\n"
         "                     recorded in the log is used unless --config names another (then\n"
         "                     differences are reported and the exit status is 0)\n"
         "\n"
         "exit status: 0 goal reached or clean stop, 1 runtime failure (collision, timeout,\n"
         "stuck, safe stop), 2 usage or configuration error\n";
}

std::optional<CliOptions> parse_cli(const std::vector<std::string>& args, std::string& error) {
  CliOptions o;
  auto value = [&](std::size_t& i, const std::string& flag) -> const std::string* {
    if (i + 1 >= args.size()) {
      error = flag + " needs a value";
      return nullptr;
    }
    return &args[++i];
  };
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a == "--version") {
      o.version = true;
    } else if (a == "--realtime") {
      o.realtime = true;
    } else if (a == "--fast") {
      o.realtime = false;
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--config") {
      const auto* v = value(i, a);
      if (!v) return std::nullopt;
      o.config = *v;
    } else if (a == "--log") {
      const auto* v = value(i, a);
      if (!v) return std::nullopt;
      o.log = *v;
    } else if (a == "--replay") {
      const auto* v = value(i, a);
      if (!v) return std::nullopt;
      o.replay = *v;
    } else if (a == "--summary") {
      const auto* v = value(i, a);
      if (!v) return std::nullopt;
      o.summary = *v;
    } else if (a == "--seed") {
      const auto* v = value(i, a);
      if (!v) return std::nullopt;
      std::uint64_t s = 0;
      const auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), s);
      if (ec != std::errc() || p != v->data() + v->size()) {
        error = "--seed " + *v + ": must be a non-negative integer";
        return std::nullopt;
      }
      o.seed = s;
    } else if (a == "--duration") {
      const auto* v = value(i, a);
      if (!v) return std::nullopt;
      std::size_t used = 0;
      double d = 0.0;
      try {
        d = std::stod(*v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v->size() || !std::isfinite(d) || d <= 0.0) {
        error = "--duration " + *v + ": must be a positive number of seconds";
        return std::nullopt;
      }
      o.duration_s = d;
    } else {
      error = "unknown option " + a;
      return std::nullopt;
    }
  }
  if (!o.replay.empty() && (!o.log.empty() || o.realtime)) {
    error = "--replay cannot be combined with --log or --realtime";
    return std::nullopt;
  }
  if (!o.help && !o.version && o.config.empty() && o.replay.empty()) {
    error = "--config FILE is required";
    return std::nullopt;
  }
  return o;
}

}  // namespace carenav::rt
