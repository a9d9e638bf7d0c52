#pragma once
// What a run's MCAP log holds, for the JSON summary (run_result.hpp, report.cpp).
#include <cstdint>
#include <string>
#include <vector>

namespace carenav::rt::telemetry {

struct LogChannelSummary {
  std::string topic, schema_name, schema_encoding, message_encoding;
  std::uint64_t message_count = 0;
};

/// The channel part has the shape of tools/mcap-validate's EXPECTED.json, so the
/// summary's "log" object is what the independent validator checks the file against.
struct LogSummary {
  std::string file;                   ///< empty: no log was written
  std::string compression;            ///< "zstd"
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t telemetry_drops = 0;  ///< records the writer never saw (queues full)
  std::uint64_t events = 0;           ///< /events messages
  double writer_cpu_s = 0.0;          ///< wall time spent formatting and writing (reported, not logged)
  std::string error;                  ///< why logging stopped early (disk full, ...), else empty
  std::vector<LogChannelSummary> channels;
};

}  // namespace carenav::rt::telemetry
