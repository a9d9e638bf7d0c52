#pragma once
// Command line of `carenav-eval explain` (explain.hpp).
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "carenav/eval/cli.hpp"
#include "carenav/eval/explain.hpp"

namespace carenav::eval {

/// --first-failure searched every episode and all of them succeeded.
inline constexpr int kExitNoFailure = 3;

struct ExplainCommand {
  ExplainOptions options;
  bool quiet = false;
  bool help = false;
};

/// Parses the arguments after `explain`; nullopt with `error` for a usage error.
/// `defaults.data_dir` is --data's default (the other defaults are unused).
std::optional<ExplainCommand> parse_explain_args(const std::vector<std::string>& args, const CliDefaults& defaults,
                                                 std::string& error);
std::string explain_usage();
/// Runs the whole command: exit 0 (explained), 3 (--first-failure found none),
/// 2 usage or configuration error (message on `err`), 1 output failure.
int run_explain_command(const std::vector<std::string>& args, const CliDefaults& defaults, std::ostream& out,
                        std::ostream& err);

}  // namespace carenav::eval
