#pragma once
// The run's summary: JSON for machines, a short text for people, and a PNG of the
// map with the robot's and people's paths. Not real-time safe (after the run).
#include <filesystem>
#include <iosfwd>
#include <string>

#include "carenav/core/grid.hpp"
#include "carenav/rt/run_result.hpp"

namespace carenav::rt {

/// JSON text of the summary (stable key order, one key per line).
std::string summary_json(const RunResult& r);
/// A few human lines: outcome, times, distances, timing, drops, hash.
void print_report(const RunResult& r, std::ostream& os);
/// Writes the picture; returns false (and says why in `error`) if it cannot.
bool write_run_png(const RunResult& r, const OccupancyGrid& map, const std::filesystem::path& png, std::string& error);
/// The hash as 16 lower-case hex digits.
std::string hex64(std::uint64_t v);

}  // namespace carenav::rt
