// carenav-mcap-check FILE.mcap... — verifies carenav MCAP logs with McapReader
// (magic, record lengths, chunk/data/summary CRCs, message indexes, statistics)
// and prints per-channel counts. Exit 0 when every file is complete and clean,
// 1 when any is damaged (each problem printed with its byte offset), 2 for usage.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>

#include "carenav/hal/log/mcap_reader.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: %s FILE.mcap...\n", argv[0]);
    return 2;
  }
  int status = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path path = argv[i];
    carenav::hal::McapReader reader;
    std::map<std::uint16_t, std::uint64_t> counts;
    std::uint64_t first = UINT64_MAX, last = 0;
    const auto& r = reader.read(path, [&](const carenav::hal::McapMessageView& m) {
      first = std::min(first, m.log_time);
      last = std::max(last, m.log_time);
      ++counts[m.channel->id];
    });
    std::printf("%s: %llu messages, %llu chunks, %.3f s of log\n", path.c_str(),
                static_cast<unsigned long long>(r.messages), static_cast<unsigned long long>(r.chunks),
                r.messages > 0 ? static_cast<double>(last - first) * 1e-9 : 0.0);
    for (const auto& [id, ch] : reader.channels()) {
      const auto* s = reader.schema(ch.schema_id);
      std::printf("  %-24s %-26s %8llu\n", ch.topic.c_str(), s != nullptr ? s->name.c_str() : "(no schema)",
                  static_cast<unsigned long long>(counts[id]));
    }
    if (r.ok()) {
      std::printf("  OK (data CRC %s, summary CRC %s)\n", r.data_crc_verified ? "verified" : "absent",
                  r.summary_crc_verified ? "verified" : "absent");
    } else {
      std::fputs(r.describe(path).c_str(), stdout);
      status = 1;
    }
  }
  return status;
}
