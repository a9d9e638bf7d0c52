#pragma once
// Command line of `carenav-eval motion`.
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "carenav/eval/motion.hpp"

namespace carenav::eval {

struct MotionCommand {
  std::vector<std::filesystem::path> data;
  std::filesystem::path out = "out/motion";
  MotionEvalConfig config;
  bool quiet = false;
  bool help = false;
};

/// Parses the arguments after `motion`; nullopt with `error` for a usage error.
std::optional<MotionCommand> parse_motion_args(const std::vector<std::string>& args, std::string& error);
std::string motion_usage();
/// Runs the whole command: exit 0, 2 for usage or bad data (the reader's
/// "<file>:<line>: ..." message on `err`), 1 for output failures.
int run_motion_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace carenav::eval
