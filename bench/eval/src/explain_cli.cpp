#include "carenav/eval/explain_cli.hpp"

#include <exception>
#include <ostream>

#include "carenav/core/validation.hpp"
#include "carenav/eval/cli_parse.hpp"

namespace carenav::eval {

std::string explain_usage() {
  return "usage: carenav-eval explain --scenario FILE --planner SPEC [--episode N | --first-failure] [options]\n"
         "Re-runs one episode of the scenario suite exactly as `carenav-eval scenarios` runs it (same seed,\n"
         "episode draw, planner spec and perception) with the controller's log on, and writes to --out:\n"
         "episode.mcap (the controller's MCAP log), config.yaml (the episode's configuration: `carenav\n"
         "--config DIR/config.yaml --fast` runs it again), frames/frame_NNNN.png and explain.md.\n"
         "  --scenario FILE       one scenario file (as in --suite)\n"
         "  --planner SPEC        one planner as --planners takes it, e.g. pa, pa:policy=step:unexplored=off\n"
         "  --episode N           the episode to explain (default 0); must be < --episodes\n"
         "  --first-failure       run episodes 0..M-1 in order and explain the first that did not succeed\n"
         "  --episodes M          the suite's size: --episode's range, or how many --first-failure runs\n"
         "                        (default 50; 20 with --first-failure)\n"
         "  --seed S              suite seed (default 1)\n"
         "  --perception MODE     oracle | pipeline (default: as `scenarios`)\n"
         "  --out DIR             output folder (default out/explain)\n"
         "  --data DIR            data folder for ${data} and `requires` (default $CARENAV_DATA_DIR, else ../shared/data)\n"
         "  --frame-period S      a frame every S seconds of sim time (default 0.5) ...\n"
         "  --end-window S        ... and over the last S seconds (default 3) ...\n"
         "  --end-period S        ... one every S seconds (default 0.1)\n"
         "  --quiet               no progress lines\n"
         "  --help                this text\n"
         "Exit status: 0 explained, 3 --first-failure found no failure, 2 usage or scenario error, 1 other failure.\n";
}

std::optional<ExplainCommand> parse_explain_args(const std::vector<std::string>& args, const CliDefaults& defaults,
                                                 std::string& error) {
  ExplainCommand c;
  ExplainOptions& o = c.options;
  o.data_dir = defaults.data_dir;
  bool have_episode = false, have_episodes = false;
  o.command_line = "carenav-eval explain";
  for (const auto& a : args) o.command_line += " " + a;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) {
        error = a + ": needs a value";
        return false;
      }
      out = args[++i];
      return true;
    };
    auto seconds = [&](const std::string& v, double& out) {
      if (!parse_number(v, out) || !(out > 0.0)) {
        error = a + " " + v + ": must be a number of seconds > 0";
        return false;
      }
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      c.help = true;
    } else if (a == "--quiet") {
      c.quiet = true;
    } else if (a == "--first-failure") {
      o.first_failure = true;
    } else if (a == "--scenario") {
      if (!value(v)) return std::nullopt;
      o.scenario = v;
    } else if (a == "--planner") {
      if (!value(v)) return std::nullopt;
      o.planner = v;
    } else if (a == "--episode") {
      if (!value(v)) return std::nullopt;
      if (!parse_number(v, o.episode)) {
        error = "--episode " + v + ": must be a non-negative integer";
        return std::nullopt;
      }
      have_episode = true;
    } else if (a == "--episodes") {
      if (!value(v)) return std::nullopt;
      if (!parse_number(v, o.episodes) || o.episodes == 0) {
        error = "--episodes " + v + ": must be a positive integer";
        return std::nullopt;
      }
      have_episodes = true;
    } else if (a == "--seed") {
      if (!value(v)) return std::nullopt;
      if (!parse_number(v, o.seed)) {
        error = "--seed " + v + ": must be a non-negative integer";
        return std::nullopt;
      }
    } else if (a == "--perception") {
      if (!value(v)) return std::nullopt;
      if (v != "oracle" && v != "pipeline") {
        error = "--perception " + v + ": must be oracle or pipeline";
        return std::nullopt;
      }
      o.perception = v;
    } else if (a == "--out") {
      if (!value(v)) return std::nullopt;
      o.out = v;
    } else if (a == "--data") {
      if (!value(v)) return std::nullopt;
      o.data_dir = v;
    } else if (a == "--frame-period") {
      if (!value(v) || !seconds(v, o.frame_period_s)) return std::nullopt;
    } else if (a == "--end-window") {
      if (!value(v) || !seconds(v, o.end_window_s)) return std::nullopt;
    } else if (a == "--end-period") {
      if (!value(v) || !seconds(v, o.end_period_s)) return std::nullopt;
    } else {
      error = a + ": unknown option";
      return std::nullopt;
    }
  }
  if (c.help) return c;
  if (o.scenario.empty()) {
    error = "--scenario FILE is required";
    return std::nullopt;
  }
  if (o.planner.empty()) {
    error = "--planner SPEC is required";
    return std::nullopt;
  }
  if (have_episode && o.first_failure) {
    error = "--episode and --first-failure exclude each other";
    return std::nullopt;
  }
  if (o.first_failure && !have_episodes) o.episodes = 20;  // a search: fewer than a whole suite by default
  if (!o.first_failure && o.episode >= o.episodes) {
    error = "--episode " + std::to_string(o.episode) + ": out of range for a suite of " + std::to_string(o.episodes) +
            " episodes (0.." + std::to_string(o.episodes - 1) + "; --episodes M sets the suite's size)";
    return std::nullopt;
  }
  return c;
}

int run_explain_command(const std::vector<std::string>& args, const CliDefaults& defaults, std::ostream& out,
                        std::ostream& err) {
  std::string error;
  const auto cmd = parse_explain_args(args, defaults, error);
  if (!cmd) {
    err << "carenav-eval explain: " << error << "\n\n" << explain_usage();
    return kExitUsage;
  }
  if (cmd->help) {
    out << explain_usage();
    return kExitOk;
  }
  const ExplainOptions& o = cmd->options;
  ExplainResult r;
  try {
    r = explain(o, [&](const std::string& line) {
      if (!cmd->quiet) err << "carenav-eval explain: " << line << std::endl;
    });
  } catch (const ConfigError& e) {
    err << "carenav-eval explain: configuration error\n" << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "carenav-eval explain: failure: " << e.what() << "\n";
    return kExitFailure;
  }
  if (!r.found) {
    err << "carenav-eval explain: all " << o.episodes << " episodes (0.." << o.episodes - 1 << ") of "
        << o.scenario.string() << " succeeded with " << o.planner << "; nothing to explain, nothing written\n";
    return kExitNoFailure;
  }
  out << "episode " << r.episode << ": " << to_string(r.metrics.outcome) << " at " << r.metrics.sim_time_s << " s; "
      << r.reading << "\n"
      << "carenav-eval explain: "
      << (r.ran ? std::to_string(r.frames) + " frames, episode.mcap, config.yaml and explain.md"
                : std::string("the controller could not be built (no log, no frames); config.yaml and explain.md"))
      << " in " << o.out.string() << "\n";
  if (r.ran && !r.log.ok) {
    err << "carenav-eval explain: episode.mcap fails the log check:\n" << r.log.issues;
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace carenav::eval
