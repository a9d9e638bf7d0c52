#pragma once
// The `carenav` command line. Parsing is separate from main() so it is tested.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace carenav::rt {

struct CliOptions {
  std::string config;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  std::string summary;      ///< JSON path; the PNG goes next to it
  std::string log;          ///< --log FILE.mcap: record the run (README "Logs")
  std::string replay;       ///< --replay FILE.mcap: replay a recorded run instead of running the simulator
  bool realtime = false;    ///< --realtime (threads, wall clock) vs --fast (deterministic, default)
  bool help = false;
  bool version = false;
  bool quiet = false;
};

/// Exit codes (README): 0 goal reached / clean stop, 1 runtime failure, 2 usage or configuration error.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

/// Parses argv[1..]; on error returns nullopt and sets `error`.
std::optional<CliOptions> parse_cli(const std::vector<std::string>& args, std::string& error);
std::string usage_text();

}  // namespace carenav::rt
