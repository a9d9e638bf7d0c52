#pragma once
// Command line of `carenav-eval scenarios` (the other subcommands come later).
#include <optional>
#include <string>
#include <vector>

#include "carenav/eval/suite.hpp"

namespace carenav::eval {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

/// Defaults that come from the environment, passed in so parsing stays testable.
struct CliDefaults {
  std::filesystem::path suite;     ///< default --suite
  std::filesystem::path data_dir;  ///< default --data
  unsigned jobs = 1;               ///< default --jobs
};

struct ScenariosCommand {
  SuiteOptions options;
  bool help = false;
};

/// Parses the arguments after `scenarios`; nullopt with `error` for a usage error.
std::optional<ScenariosCommand> parse_scenarios_args(const std::vector<std::string>& args, const CliDefaults& defaults,
                                                     std::string& error);
std::string scenarios_usage();

}  // namespace carenav::eval
