#pragma once
// `carenav-eval hindsight` (hindsight.hpp): the hindsight bound over the suite's
// episodes, optionally set against a `scenarios` run's outcomes (--compare).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "carenav/eval/cli.hpp"
#include "carenav/eval/hindsight.hpp"

namespace carenav::eval {

struct HindsightOptions {
  std::vector<std::filesystem::path> suite;
  std::string planner = "pa";     ///< whose configuration gives the limits (velocity, acceleration, goal tolerance)
  std::size_t episodes = 50;
  std::uint64_t seed = 1;
  unsigned jobs = 1;
  std::filesystem::path out = "out/hindsight";
  std::filesystem::path data_dir;
  std::filesystem::path compare;  ///< a `scenarios` summary.json of the same suite seed (empty: none)
  HindsightConfig search;
  bool quiet = false;
};

struct HindsightEpisode {
  std::size_t episode = 0;
  HindsightResult result;  ///< commands and path dropped once summarised
};

struct HindsightScenario {
  std::string name, title, skipped;
  std::vector<HindsightEpisode> episodes;
};

/// Runs the bound on episodes 0..episodes−1 of every scenario (the suite's own
/// draws, planner `planner`). Throws ConfigError for bad options or scenarios.
std::vector<HindsightScenario> run_hindsight(const HindsightOptions& o);

/// hindsight.json and hindsight.md; `compare_json` is the --compare file's text
/// (empty: no comparison). Throws ConfigError if it is not a summary.json of the
/// same seed.
std::string hindsight_json(const HindsightOptions& o, const std::vector<HindsightScenario>& r);
std::string hindsight_markdown(const HindsightOptions& o, const std::vector<HindsightScenario>& r,
                               const std::string& compare_json);

struct HindsightCommandLine {
  HindsightOptions options;
  bool help = false;
};
std::optional<HindsightCommandLine> parse_hindsight_args(const std::vector<std::string>& args,
                                                         const CliDefaults& defaults, std::string& error);
std::string hindsight_usage();
/// Exit 0 ran, 2 usage or configuration error, 1 output failure.
int run_hindsight_command(const std::vector<std::string>& args, const CliDefaults& defaults, std::ostream& out,
                          std::ostream& err);

}  // namespace carenav::eval
