// carenav-eval: the evaluations of bench/ (DESIGN §2). Subcommands: `scenarios`
// (navigation suite), `explain` (one of its episodes, why it failed), `hindsight` (which of them could
// have been driven without contact, knowing the future), `tracking` and `tracking-sim` (people trackers on recorded or
// simulated scans) and `motion` (people motion model against pedestrian trajectories).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "carenav/core/validation.hpp"
#include "carenav/eval/cli.hpp"
#include "carenav/eval/explain_cli.hpp"
#include "carenav/eval/hindsight_cli.hpp"
#include "carenav/eval/motion_cli.hpp"
#include "carenav/eval/suite.hpp"
#include "carenav/eval/tracking_sim.hpp"  // tracking-sim
#include "carenav/eval/tracking_cli.hpp"
#include "carenav/eval/train_legs.hpp"

namespace {

using namespace carenav::eval;
namespace fs = std::filesystem;

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

/// One progress line: rewritten in place on a terminal, else one line per ~10 %.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) == 1) {}
  void operator()(std::size_t done, std::size_t total, double wall_s) {
    if (quiet_ || total == 0) return;
    const std::size_t decile = done * 10 / total;
    if (!tty_ && decile == last_decile_ && done != total) return;
    if (!tty_ && done == last_done_) return;
    last_decile_ = decile;
    last_done_ = done;
    const double rate = wall_s > 0.0 ? static_cast<double>(done) / wall_s : 0.0;
    const double eta = rate > 0.0 ? static_cast<double>(total - done) / rate : -1.0;
    char line[160];
    std::snprintf(line, sizeof line, "carenav-eval: %zu/%zu episodes, %.2f episodes/s, elapsed %s, ETA %s", done, total,
                  rate, duration_text(wall_s).c_str(), done == total ? "0s" : duration_text(eta).c_str());
    if (tty_) std::fprintf(stderr, "\r%-100s%s", line, done == total ? "\n" : "");
    else std::fprintf(stderr, "%s\n", line);
    std::fflush(stderr);
  }

 private:
  bool quiet_, tty_;
  std::size_t last_decile_ = static_cast<std::size_t>(-1);
  std::size_t last_done_ = static_cast<std::size_t>(-1);
};

/// $CARENAV_DATA_DIR if set, else the shared data folder next to the sources.
fs::path data_dir() {
  const char* env = std::getenv("CARENAV_DATA_DIR");
  return env != nullptr && *env != '\0' ? fs::path(env) : fs::path(CARENAV_SHARED_DATA_DIR);
}

bool write_text(const fs::path& file, const std::string& text) {
  std::ofstream os(file, std::ios::binary);
  os << text;
  return static_cast<bool>(os.flush());
}

int run_scenarios(const std::vector<std::string>& args) {
  CliDefaults d;
  d.suite = fs::path(CARENAV_SOURCE_DIR) / "config" / "scenarios";
  d.data_dir = data_dir();
  d.jobs = std::max(1u, std::thread::hardware_concurrency());
  std::string error;
  const auto cmd = parse_scenarios_args(args, d, error);
  if (!cmd) {
    std::cerr << "carenav-eval scenarios: " << error << "\n\n" << scenarios_usage();
    return kExitUsage;
  }
  if (cmd->help) {
    std::cout << scenarios_usage();
    return kExitOk;
  }
  const SuiteOptions& o = cmd->options;
  Progress progress(o.quiet);
  SuiteResult result;
  try {
    result = run_suite(o, [&](std::size_t done, std::size_t total, double wall) { progress(done, total, wall); });
  } catch (const carenav::ConfigError& e) {
    std::cerr << "carenav-eval scenarios: configuration error\n" << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "carenav-eval scenarios: failure: " << e.what() << "\n";
    return kExitFailure;
  }
  for (const auto& s : result.scenarios) {
    if (!s.skipped.empty()) std::cerr << "carenav-eval: skipped " << s.scenario.name << ": " << s.skipped << "\n";
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    std::cerr << "carenav-eval: cannot create " << o.out.string() << ": " << ec.message() << "\n";
    return kExitFailure;
  }
  nlohmann::ordered_json run;  // timings live here, not in summary.json
  run["wall_time_s"] = result.wall_s;
  run["episodes"] = result.episodes_run;
  run["episodes_per_s"] = result.wall_s > 0.0 ? static_cast<double>(result.episodes_run) / result.wall_s : 0.0;
  run["jobs"] = o.jobs;
  run["hardware_threads"] = std::thread::hardware_concurrency();
  if (!write_text(o.out / "summary.json", summary_json(result)) ||
      !write_text(o.out / "summary.md", summary_markdown(result)) ||
      !write_text(o.out / "run.json", run.dump(2) + "\n")) {
    std::cerr << "carenav-eval: cannot write the summaries in " << o.out.string() << "\n";
    return kExitFailure;
  }
  if (!write_plots(result, o.out, error)) {
    std::cerr << "carenav-eval: " << error << "\n";
    return kExitFailure;
  }
  if (!o.quiet) {
    std::cout << summary_markdown(result);
    std::printf("carenav-eval: %zu episodes in %.1f s (%.2f episodes/s, %u jobs); results in %s\n", result.episodes_run,
                result.wall_s, run["episodes_per_s"].get<double>(), o.jobs, o.out.string().c_str());
  }
  return kExitOk;
}

// tracking-sim: simulated laser data sets with truth (issue 5).
int run_tracking_sim_command(const std::vector<std::string>& args) {
  return run_tracking_sim(args, data_dir());
}
// explain: one episode of the suite, with its log, frames and a reading (issue 6).
int run_explain(const std::vector<std::string>& args) {
  CliDefaults d;
  d.data_dir = data_dir();
  return run_explain_command(args, d, std::cout, std::cerr);
}
// hindsight: could the suite's episodes have been driven without contact, knowing the future? (issue 6)
int run_hindsight(const std::vector<std::string>& args) {
  CliDefaults d;
  d.suite = fs::path(CARENAV_SOURCE_DIR) / "config" / "scenarios";
  d.data_dir = data_dir();
  d.jobs = std::max(1u, std::thread::hardware_concurrency());
  return run_hindsight_command(args, d, std::cout, std::cerr);
}
// train-legs: the leg detector's learnt single-segment classifier (issue 5).
int run_train_legs_command(const std::vector<std::string>& args) {
  return run_train_legs(args, data_dir());
}
// --- tracking (issue 5) ---
int run_tracking(const std::vector<std::string>& args) {
  const fs::path data = data_dir();
  std::string error;
  const auto cmd = parse_tracking_args(args, data / "laser" / "general_tracking_moving_1",
                                       fs::path(CARENAV_SOURCE_DIR) / "config" / "tracking", error);
  if (!cmd) {
    std::cerr << "carenav-eval tracking: " << error << "\n\n" << tracking_usage();
    return kExitUsage;
  }
  if (cmd->help) {
    std::cout << tracking_usage();
    return kExitOk;
  }
  std::vector<DatasetRun> runs;
  try {
    for (const auto& dir : cmd->data) {
      if (!fs::is_directory(dir)) {
        std::cerr << "carenav-eval tracking: skipped " << dir.string() << ": no such data set folder\n";
        continue;
      }
      const TrackingDataset d = load_tracking_dataset(dir);
      const TrackingConfigSet cfg = read_tracking_config(tracking_config_for(d.name, cmd->config, cmd->config_dir));
      if (!cmd->quiet) std::cerr << "carenav-eval tracking: " << d.name << " (" << d.size() << " scans)\n";
      TrackingEvalOptions options = cmd->options;
      if (cmd->trace) options.trace_dir = cmd->out;
      runs.push_back(evaluate_tracking(d, cfg, options));
    }
  } catch (const carenav::ConfigError& e) {
    std::cerr << "carenav-eval tracking: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "carenav-eval tracking: failure: " << e.what() << "\n";
    return kExitFailure;
  }
  if (runs.empty()) {
    std::cerr << "carenav-eval tracking: no data set to evaluate; nothing written\n";
    return kExitOk;
  }
  if (!write_tracking_outputs(runs, cmd->options, cmd->out, error)) {
    std::cerr << "carenav-eval tracking: " << error << "\n";
    return kExitFailure;
  }
  if (!cmd->quiet) std::cout << tracking_markdown(runs, cmd->options);
  std::cerr << "carenav-eval tracking: results in " << cmd->out.string() << "\n";
  return kExitOk;
}
// --- end tracking ---

struct Subcommand {
  std::string_view name;
  std::string_view summary;
  int (*run)(const std::vector<std::string>&);
};
constexpr Subcommand kSubcommands[] = {
    {"scenarios", "navigation quality over randomised scenarios, planners side by side", run_scenarios},
    {"explain", "one episode of the suite again, with its MCAP log, config, PNG frames and explain.md", run_explain},
    {"hindsight", "the hindsight bound: episodes a planner knowing people's paths could drive without contact",
     run_hindsight},
    {"motion", "people motion model (cv, fixed beta, marginal, stationary) against pedestrian trajectories",
     [](const std::vector<std::string>& a) { return run_motion_command(a, std::cout, std::cerr); }},
    {"tracking-sim", "simulated laser data sets with truth from ETH/UCY trajectories", run_tracking_sim_command},
    {"tracking", "laser people trackers on annotated recordings: CLEAR-MOT, OSPA, speed", run_tracking},
    {"train-legs", "train the leg detector's single-segment leg classifier (random forest)", run_train_legs_command},
};

std::string usage() {
  std::string s = "usage: carenav-eval <command> [options]   (carenav-eval <command> --help)\ncommands:\n";
  for (const auto& c : kSubcommands) s += "  " + std::string(c.name) + "   " + std::string(c.summary) + "\n";
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << usage();
    return kExitUsage;
  }
  if (args[0] == "--help" || args[0] == "-h") {
    std::cout << usage();
    return kExitOk;
  }
  for (const auto& c : kSubcommands) {
    if (args[0] == c.name) return c.run(std::vector<std::string>(args.begin() + 1, args.end()));
  }
  std::cerr << "carenav-eval: unknown command " << args[0] << "\n\n" << usage();
  return kExitUsage;
}
