#pragma once
// A deterministic multi-channel log for the MCAP tests and the node validator
// fixture: Foxglove JSON channels plus a binary channel, many chunks.
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "carenav/hal/log/foxglove_messages.hpp"
#include "carenav/hal/log/foxglove_schemas.hpp"
#include "carenav/hal/log/mcap_writer.hpp"

namespace carenav::hal::test {

struct WrittenMessage {
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  std::string data;
};

struct TestLog {
  std::vector<std::string> topics;  ///< by channel id - 1
  std::vector<std::string> schema_names, schema_encodings, message_encodings;
  std::vector<WrittenMessage> messages;  ///< in write order

  /// EXPECTED.json for tools/mcap-validate/validate.mjs.
  nlohmann::json expected(const std::string& compression) const {
    nlohmann::json channels = nlohmann::json::array();
    for (std::size_t c = 0; c < topics.size(); ++c) {
      std::size_t n = 0;
      for (const auto& m : messages) n += m.channel == c + 1 ? 1 : 0;
      channels.push_back({{"topic", topics[c]},
                          {"schema_name", schema_names[c]},
                          {"schema_encoding", schema_encodings[c]},
                          {"message_encoding", message_encodings[c]},
                          {"message_count", n}});
    }
    return {{"message_count", messages.size()}, {"compression", compression}, {"channels", channels}};
  }
};

/// Writes `n` messages round-robin-ish over five channels with log times that
/// never decrease (or, with `jitter`, that go back by up to 5 ms now and then).
inline TestLog write_test_log(const std::filesystem::path& path, McapCompression compression, std::size_t chunk_size,
                              int n = 400, bool jitter = false) {
  using foxglove::Schema;
  McapWriter w;
  McapWriterOptions o;
  o.compression = compression;
  o.chunk_size = chunk_size;
  w.open(path, o);
  TestLog log;
  auto add = [&](Schema s, const std::string& topic) {
    const auto sid = w.add_schema(foxglove::schema_name(s), foxglove::kSchemaEncoding, foxglove::schema_json(s));
    const auto cid = w.add_channel(sid, topic, foxglove::kMessageEncoding, {{"frame", "map"}});
    log.topics.push_back(topic);
    log.schema_names.emplace_back(foxglove::schema_name(s));
    log.schema_encodings.emplace_back(foxglove::kSchemaEncoding);
    log.message_encodings.emplace_back(foxglove::kMessageEncoding);
    return cid;
  };
  const auto scan_ch = add(Schema::kLaserScan, "/scan");
  const auto tf_ch = add(Schema::kFrameTransform, "/tf");
  const auto people_ch = add(Schema::kSceneUpdate, "/people");
  const auto log_ch = add(Schema::kLog, "/events");
  const auto raw_schema = w.add_schema("carenav.RawBytes", "x-carenav-raw", "opaque test payload");
  const auto raw_ch = w.add_channel(raw_schema, "/raw", "x-carenav-raw");
  log.topics.emplace_back("/raw");
  log.schema_names.emplace_back("carenav.RawBytes");
  log.schema_encodings.emplace_back("x-carenav-raw");
  log.message_encodings.emplace_back("x-carenav-raw");

  std::mt19937 rng(42);
  std::vector<std::uint32_t> seq(6, 0);
  TimeNs t = 1'000'000'000;
  for (int i = 0; i < n; ++i) {
    t += static_cast<TimeNs>(rng() % 20'000'000);  // 0..20 ms, equal times happen rarely
    TimeNs log_time = t;
    if (jitter && i % 7 == 3) log_time -= 5'000'000;
    WrittenMessage m;
    m.log_time = static_cast<std::uint64_t>(log_time);
    m.publish_time = static_cast<std::uint64_t>(log_time - 1000);
    switch (rng() % 5) {
      case 0: {
        LaserScan scan;
        scan.stamp = log_time;
        scan.angle_min = -2.0f;
        scan.angle_increment = 0.01f;
        scan.range_min = 0.05f;
        scan.range_max = 30.0f;
        scan.ranges.resize(50 + rng() % 300);
        for (auto& r : scan.ranges) r = 0.1f + static_cast<float>(rng() % 2900) * 0.01f;
        m.channel = scan_ch;
        m.data = foxglove::laser_scan(scan);
        break;
      }
      case 1:
        m.channel = tf_ch;
        m.data = foxglove::frame_transform(log_time, "map", "base_link", {0.01 * i, 0.5, 0.001 * i});
        break;
      case 2: {
        std::vector<PersonEstimate> people(rng() % 4);
        for (std::size_t k = 0; k < people.size(); ++k) {
          people[k].id = static_cast<std::uint32_t>(k + 1);
          people[k].p_map = {1.0 + static_cast<double>(k), 2.0};
        }
        m.channel = people_ch;
        m.data = foxglove::people_scene(log_time, "map", people);
        break;
      }
      case 3:
        m.channel = log_ch;
        m.data = foxglove::log_entry(log_time, foxglove::LogLevel::kInfo, "event " + std::to_string(i));
        break;
      default: {
        m.channel = raw_ch;
        m.data.resize(rng() % 2500);  // includes empty payloads
        for (auto& c : m.data) c = static_cast<char>(rng() & 0xFF);
        break;
      }
    }
    m.sequence = seq[m.channel]++;
    w.write(m.channel, m.sequence, static_cast<TimeNs>(m.log_time), static_cast<TimeNs>(m.publish_time), m.data);
    log.messages.push_back(std::move(m));
  }
  w.close();
  return log;
}

}  // namespace carenav::hal::test
