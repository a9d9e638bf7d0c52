#pragma once
// Command line of `carenav-eval tracking` (issue 5).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "carenav/eval/tracking_eval.hpp"

namespace carenav::eval {

struct TrackingCommand {
  std::vector<std::filesystem::path> data;  ///< data set folders
  std::filesystem::path out = "out/tracking";
  std::filesystem::path config;             ///< tracker YAML for every data set; empty: per data set
  std::filesystem::path config_dir;         ///< where <data set name>.yaml is looked up
  TrackingEvalOptions options;
  bool quiet = false;
  bool trace = false;  ///< write per-scan traces into `out` (TrackingEvalOptions::trace_dir)
  bool help = false;
};

/// Parses the arguments after `tracking`; `default_data` is used without --data.
/// nullopt with `error` for a usage error.
std::optional<TrackingCommand> parse_tracking_args(const std::vector<std::string>& args,
                                                   const std::filesystem::path& default_data,
                                                   const std::filesystem::path& config_dir, std::string& error);
std::string tracking_usage();
/// "benchmark" | "all" | "MIN:MAX" (degrees) into o.sector / o.sector_deg; false if malformed.
bool parse_sector(const std::string& s, TrackingEvalOptions& o);
/// "FROM:TO" (decimal scan indices, FROM <= TO) into first/last; false otherwise.
bool parse_scan_span(const std::string& s, std::size_t& first, std::size_t& last);

/// The tracker YAML for a data set: `explicit_config` if given, else
/// `config_dir/<name>.yaml` if it exists, else empty (the defaults).
std::filesystem::path tracking_config_for(const std::string& name, const std::filesystem::path& explicit_config,
                                          const std::filesystem::path& config_dir);

}  // namespace carenav::eval
