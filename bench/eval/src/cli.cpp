#include "carenav/eval/cli.hpp"

#include "carenav/eval/cli_parse.hpp"

#include <algorithm>
#include <charconv>

namespace carenav::eval {
namespace {

}  // namespace

std::string scenarios_usage() {
  return "usage: carenav-eval scenarios [options]\n"
         "Runs every scenario x planner x episode in the deterministic simulator and writes\n"
         "summary.json, summary.md and PNG plots.\n"
         "  --suite DIR|FILE...   scenario files or folders of *.yaml (default: config/scenarios)\n"
         "  --planners a,b        planners to compare (default gdwa,gdwa-mo); options as name:key=value:...,\n"
         "                        e.g. pa:policy=step:unexplored=off, pa-beta:beta=1.59 (keys of\n"
         "                        planner.collision_probability; a dotted key is a path under planner:\n"
         "                        pa:dwa.v_min=-0.2)\n"
         "  --episodes N          episodes per scenario and planner (default 50)\n"
         "  --seed S              suite seed; episode i of a scenario is the same for every planner (default 1)\n"
         "  --jobs N              episodes in parallel threads (default: number of cores); results do not depend on it\n"
         "  --out DIR             output folder (default out/eval)\n"
         "  --data DIR            data folder for ${data} and `requires` (default $CARENAV_DATA_DIR, else ../shared/data)\n"
         "  --perception MODE     oracle | pipeline for every planner (default: oracle for planners that need people)\n"
         "  --quiet               no progress line\n"
         "  --help                this text\n"
         "Exit status: 0 the suite ran (whatever the episodes' outcomes), 2 usage or scenario error, 1 other failure.\n";
}

std::optional<ScenariosCommand> parse_scenarios_args(const std::vector<std::string>& args, const CliDefaults& defaults,
                                                     std::string& error) {
  ScenariosCommand c;
  c.options.jobs = defaults.jobs;
  c.options.data_dir = defaults.data_dir;
  c.options.out = "out/eval";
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
    std::string v;
    if (a == "--help" || a == "-h") {
      c.help = true;
    } else if (a == "--quiet") {
      c.options.quiet = true;
    } else if (a == "--suite") {
      if (!value(v)) return std::nullopt;
      c.options.suite.emplace_back(v);
      while (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0) c.options.suite.emplace_back(args[++i]);
    } else if (a == "--planners") {
      if (!value(v)) return std::nullopt;
      c.options.planners = split_commas(v);
      for (const auto& p : c.options.planners) {
        if (p.empty()) {
          error = "--planners " + v + ": empty planner name";
          return std::nullopt;
        }
      }
    } else if (a == "--episodes") {
      if (!value(v)) return std::nullopt;
      if (!parse_number(v, c.options.episodes) || c.options.episodes == 0) {
        error = "--episodes " + v + ": must be a positive integer";
        return std::nullopt;
      }
    } else if (a == "--seed") {
      if (!value(v)) return std::nullopt;
      if (!parse_number(v, c.options.seed)) {
        error = "--seed " + v + ": must be a non-negative integer";
        return std::nullopt;
      }
    } else if (a == "--jobs") {
      if (!value(v)) return std::nullopt;
      if (!parse_number(v, c.options.jobs) || c.options.jobs == 0 || c.options.jobs > 1024) {
        error = "--jobs " + v + ": must be an integer in [1, 1024]";
        return std::nullopt;
      }
    } else if (a == "--out") {
      if (!value(v)) return std::nullopt;
      c.options.out = v;
    } else if (a == "--data") {
      if (!value(v)) return std::nullopt;
      c.options.data_dir = v;
    } else if (a == "--perception") {
      if (!value(v)) return std::nullopt;
      if (v != "oracle" && v != "pipeline") {
        error = "--perception " + v + ": must be oracle or pipeline";
        return std::nullopt;
      }
      c.options.perception = v;
    } else {
      error = a + ": unknown option";
      return std::nullopt;
    }
  }
  if (c.options.suite.empty()) c.options.suite.push_back(defaults.suite);
  return c;
}

}  // namespace carenav::eval
