// MCAP writer and reader: round trips (both compressions, many chunks), the
// summary, crash-truncated files, corrupt chunks and magic, API misuse.
#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include <gtest/gtest.h>

#include "carenav/hal/log/crc32.hpp"
#include "carenav/hal/log/mcap_format.hpp"
#include "carenav/hal/log/mcap_reader.hpp"
#include "mcap_test_log.hpp"

namespace carenav::hal {
namespace {

// A fresh directory per test, removed at the end ('/' of parameterised names flattened).
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("carenav_hal_log_") + info->test_suite_name() + "_" + info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    path = std::filesystem::path(::testing::TempDir()) / name;
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};
using test::TestLog;
using test::write_test_log;

std::string slurp(const std::filesystem::path& p) {
  std::string s(std::filesystem::file_size(p), '\0');
  std::ifstream in(p, std::ios::binary);
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}
void spit(const std::filesystem::path& p, std::string_view s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}
std::string as_string(const std::vector<std::byte>& b) { return {reinterpret_cast<const char*>(b.data()), b.size()}; }

/// Writes the test log to `path` and reads it back whole in file order into `all`:
/// the reference the corruption tests compare against. Fatal failure when the
/// clean file does not read back cleanly (call in ASSERT_NO_FATAL_FAILURE).
void write_and_read_back(const std::filesystem::path& path, McapCompression compression, std::size_t chunk_size,
                         int count, std::vector<McapMessage>& all) {
  write_test_log(path, compression, chunk_size, count);
  McapReader reader;
  all = reader.read_all(path, McapOrder::kFile);
  ASSERT_TRUE(reader.report().ok()) << reader.report().describe(path);
}

void expect_same(const test::WrittenMessage& w, const McapMessage& r) {
  EXPECT_EQ(w.channel, r.channel_id);
  EXPECT_EQ(w.sequence, r.sequence);
  EXPECT_EQ(w.log_time, r.log_time);
  EXPECT_EQ(w.publish_time, r.publish_time);
  EXPECT_EQ(w.data, as_string(r.data));
}

TEST(Crc32, KnownValueAndIncremental) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(s, 9), 0xCBF43926u);
  EXPECT_EQ(crc32(s, 0), 0u);
  std::string big(1000, '\0');
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>(i * 7 + 3);
  std::uint32_t st = kCrc32Init;
  st = crc32_update(st, big.data(), 3);
  st = crc32_update(st, big.data() + 3, 500);
  st = crc32_update(st, big.data() + 503, big.size() - 503);
  EXPECT_EQ(crc32_final(st), crc32(big.data(), big.size()));
}

class McapRoundTrip : public ::testing::TestWithParam<McapCompression> {};

TEST_P(McapRoundTrip, ExactBytesOrderAndCounts) {
  const TempDir tmp;
  const auto path = tmp.path / "log.mcap";
  const TestLog log = write_test_log(path, GetParam(), 16 * 1024);
  McapReader reader;
  const auto got = reader.read_all(path, McapOrder::kFile);
  const McapReadReport& r = reader.report();
  ASSERT_TRUE(r.ok()) << r.describe(path);
  EXPECT_TRUE(r.data_crc_verified);
  EXPECT_TRUE(r.summary_crc_verified);
  EXPECT_GT(r.chunks, 5u) << "the test must cross chunk boundaries";
  EXPECT_EQ(r.bad_chunks, 0u);
  ASSERT_EQ(got.size(), log.messages.size());
  for (std::size_t i = 0; i < got.size(); ++i) expect_same(log.messages[i], got[i]);

  ASSERT_EQ(reader.channels().size(), log.topics.size());
  for (const auto& [id, ch] : reader.channels()) {
    EXPECT_EQ(ch.topic, log.topics[id - 1u]);
    EXPECT_EQ(ch.message_encoding, log.message_encodings[id - 1u]);
    const McapSchemaInfo* s = reader.schema(ch.schema_id);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->name, log.schema_names[id - 1u]);
    EXPECT_EQ(s->encoding, log.schema_encodings[id - 1u]);
  }
  EXPECT_EQ(reader.channel(1)->metadata.at("frame"), "map");
  if (GetParam() == McapCompression::kZstd) {
    EXPECT_LT(std::filesystem::file_size(path), 600'000u) << "zstd should shrink the JSON";
  }
}

TEST_P(McapRoundTrip, LogTimeOrderIsStable) {
  const TempDir tmp;
  const auto path = tmp.path / "jitter.mcap";
  const TestLog log = write_test_log(path, GetParam(), 8 * 1024, 300, /*jitter=*/true);
  std::vector<std::size_t> order(log.messages.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return log.messages[a].log_time < log.messages[b].log_time; });
  ASSERT_FALSE(std::is_sorted(log.messages.begin(), log.messages.end(),
                              [](const auto& a, const auto& b) { return a.log_time < b.log_time; }));
  McapReader reader;
  const auto got = reader.read_all(path, McapOrder::kLogTime);
  ASSERT_TRUE(reader.report().ok()) << reader.report().describe(path);
  ASSERT_EQ(got.size(), order.size());
  for (std::size_t i = 0; i < got.size(); ++i) expect_same(log.messages[order[i]], got[i]);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(McapCompression::kZstd, McapCompression::kNone),
                         [](const auto& p) { return p.param == McapCompression::kZstd ? "zstd" : "none"; });

TEST(McapWriter, EmptyLogIsValid) {
  const TempDir tmp;
  const auto path = tmp.path / "empty.mcap";
  McapWriter w;
  w.open(path);
  w.add_channel(0, "/nothing", "json");
  w.close();
  McapReader reader;
  EXPECT_TRUE(reader.read_all(path).empty());
  EXPECT_TRUE(reader.report().ok()) << reader.report().describe(path);
  EXPECT_EQ(reader.channels().size(), 1u);
}

TEST(McapWriter, MetadataIsWrittenAndSurvivesLaterDamage) {
  const TempDir tmp;
  const auto path = tmp.path / "meta.mcap";
  McapWriter w;
  w.open(path);
  const auto ch = w.add_channel(0, "/x", "json");
  w.add_metadata("carenav.config", {{"yaml", "seed: 3\nmap: a.yaml\n"}, {"seed", "3"}});
  for (std::uint32_t i = 0; i < 50; ++i) w.write(ch, i, i * 10, i * 10, std::string(100, 'a'));
  w.close();
  McapReader reader;
  reader.read(path, nullptr);
  EXPECT_TRUE(reader.report().ok()) << reader.report().describe(path);
  ASSERT_EQ(reader.metadata().size(), 1u);
  EXPECT_EQ(reader.metadata()[0].name, "carenav.config");
  EXPECT_EQ(reader.metadata()[0].values.at("yaml"), "seed: 3\nmap: a.yaml\n");
  EXPECT_EQ(reader.metadata()[0].values.at("seed"), "3");
  // Cut the file inside the chunk that follows: the metadata before it is still read.
  const std::string bytes = slurp(path);
  const auto cut = tmp.path / "cut.mcap";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, reader.metadata()[0].offset + 200);
  McapReader r2;
  r2.read(cut, nullptr);
  EXPECT_FALSE(r2.report().ok());
  ASSERT_EQ(r2.metadata().size(), 1u);
  EXPECT_EQ(r2.metadata()[0].values.at("seed"), "3");
}

TEST(McapWriter, MisuseIsReported) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  McapWriter w;
  EXPECT_THROW(w.add_schema("a", "b", "c"), std::logic_error);
  McapWriterOptions bad;
  bad.chunk_size = 10;
  try {
    w.open(dir / "x.mcap", bad);
    FAIL() << "accepted chunk_size 10";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("chunk_size"), std::string::npos) << e.what();
  }
  try {
    w.open(dir / "no_such_dir" / "x.mcap");
    FAIL() << "opened a file in a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_dir"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot create"), std::string::npos) << e.what();
  }
  w.open(dir / "x.mcap");
  EXPECT_THROW(w.open(dir / "y.mcap"), std::logic_error);
  EXPECT_THROW(w.add_channel(3, "/t", "json"), std::invalid_argument);
  const auto ch = w.add_channel(0, "/t", "json");
  EXPECT_THROW(w.write(static_cast<std::uint16_t>(ch + 1), 0, 0, 0, "{}"), std::invalid_argument);
  EXPECT_THROW(w.write(ch, 0, -1, 0, "{}"), std::invalid_argument);
  w.write(ch, 0, 5, 5, "{}");
  w.close();
  w.close();  // idempotent
  McapReader reader;
  EXPECT_EQ(reader.read_all(dir / "x.mcap").size(), 1u);
  EXPECT_TRUE(reader.report().ok()) << reader.report().describe(dir / "x.mcap");
}

// A writer that dies: everything up to the last flushed chunk is readable, and the
// reader says where the file stops.
TEST(McapReader, UnclosedFileKeepsFlushedChunks) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  const auto path = dir / "live.mcap";
  McapWriter w;
  McapWriterOptions o;
  o.chunk_size = 4096;
  w.open(path, o);
  const auto ch = w.add_channel(0, "/t", "x-raw");
  for (std::uint32_t i = 0; i < 200; ++i) w.write(ch, i, i * 1000, i * 1000, std::string(100, static_cast<char>(i)));
  const std::uint64_t before_flush_chunks = w.chunk_count();
  w.flush();
  EXPECT_EQ(w.chunk_count(), before_flush_chunks + 1);
  w.write(ch, 200, 200'000, 200'000, "lost: never flushed");
  std::filesystem::copy_file(path, dir / "crashed.mcap");
  w.close();

  McapReader reader;
  const auto got = reader.read_all(dir / "crashed.mcap");
  EXPECT_EQ(got.size(), 200u);
  const auto& r = reader.report();
  EXPECT_FALSE(r.complete);
  ASSERT_EQ(r.issues.size(), 1u) << r.describe(dir / "crashed.mcap");
  EXPECT_NE(r.issues[0].what.find("without Data End"), std::string::npos) << r.issues[0].what;
  EXPECT_EQ(r.issues[0].offset, std::filesystem::file_size(dir / "crashed.mcap"));
}

TEST(McapReader, TruncatedAtManyOffsets) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  const auto path = dir / "full.mcap";
  std::vector<McapMessage> all;
  ASSERT_NO_FATAL_FAILURE(write_and_read_back(path, McapCompression::kZstd, 4096, 150, all));
  const std::string bytes = slurp(path);
  const auto cut_path = dir / "cut.mcap";

  std::vector<std::size_t> cuts;
  for (std::size_t t = 0; t < bytes.size(); t += 211) cuts.push_back(t);
  for (std::size_t t = bytes.size() - std::min<std::size_t>(bytes.size(), 120); t < bytes.size(); ++t) cuts.push_back(t);
  for (const auto& m : all) {  // around every chunk end
    for (std::size_t d = 0; d < 3; ++d) {
      if (m.record_end + d < bytes.size()) cuts.push_back(m.record_end + d);
      if (m.record_end >= d) cuts.push_back(m.record_end - d);
    }
  }
  for (const std::size_t t : cuts) {
    spit(cut_path, std::string_view(bytes).substr(0, t));
    McapReader reader;
    const auto got = reader.read_all(cut_path, McapOrder::kFile);
    const auto& r = reader.report();
    ASSERT_FALSE(r.ok()) << "cut at " << t;
    ASSERT_FALSE(r.issues.empty()) << "cut at " << t;
    EXPECT_LE(r.issues.front().offset, t) << "cut at " << t << ": " << r.describe(cut_path);
    EXPECT_NE(r.describe(cut_path).find("offset "), std::string::npos);
    std::size_t expected = 0;
    while (expected < all.size() && all[expected].record_end <= t) ++expected;
    ASSERT_EQ(got.size(), expected) << "cut at " << t << ": " << r.describe(cut_path);
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].data, all[i].data) << "cut at " << t;
      ASSERT_EQ(got[i].log_time, all[i].log_time) << "cut at " << t;
    }
  }
}

TEST(McapReader, FlippedByteInChunkIsACrcErrorAtTheChunk) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  const auto path = dir / "none.mcap";
  std::vector<McapMessage> all;
  ASSERT_NO_FATAL_FAILURE(write_and_read_back(path, McapCompression::kNone, 4096, 150, all));
  // The third chunk: flip a byte in the middle of its (uncompressed) records.
  std::vector<std::uint64_t> chunk_offsets;
  for (const auto& m : all) {
    if (chunk_offsets.empty() || chunk_offsets.back() != m.record_offset) chunk_offsets.push_back(m.record_offset);
  }
  ASSERT_GT(chunk_offsets.size(), 3u);
  const std::uint64_t chunk = chunk_offsets[2];
  std::uint64_t chunk_end = 0;
  std::size_t in_chunk = 0;
  for (const auto& m : all) {
    if (m.record_offset == chunk) {
      chunk_end = m.record_end;
      ++in_chunk;
    }
  }
  std::string bytes = slurp(path);
  const std::uint64_t at = chunk + (chunk_end - chunk) / 2;
  bytes[at] = static_cast<char>(bytes[at] ^ 0x20);
  spit(dir / "flipped.mcap", bytes);

  McapReader reader;
  const auto got = reader.read_all(dir / "flipped.mcap", McapOrder::kFile);
  const auto& r = reader.report();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.bad_chunks, 1u);
  EXPECT_EQ(got.size(), all.size() - in_chunk) << "the other chunks stay readable";
  ASSERT_FALSE(r.issues.empty());
  EXPECT_EQ(r.issues[0].offset, chunk) << r.describe(dir / "flipped.mcap");
  EXPECT_NE(r.issues[0].what.find("CRC mismatch"), std::string::npos) << r.issues[0].what;
  const std::string text = r.describe(dir / "flipped.mcap");
  EXPECT_NE(text.find("data section CRC mismatch"), std::string::npos) << text;
  EXPECT_NE(text.find("offset " + std::to_string(chunk) + ": Chunk CRC mismatch"), std::string::npos) << text;
}

TEST(McapReader, FlippedByteInZstdChunkSkipsThatChunk) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  const auto path = dir / "zstd.mcap";
  std::vector<McapMessage> all;
  ASSERT_NO_FATAL_FAILURE(write_and_read_back(path, McapCompression::kZstd, 4096, 150, all));
  const std::uint64_t chunk = all.front().record_offset;
  const std::uint64_t end = all.front().record_end;
  std::string bytes = slurp(path);
  const std::uint64_t at = end - 20;  // inside the compressed payload
  bytes[at] = static_cast<char>(bytes[at] ^ 0x01);
  spit(dir / "flipped.mcap", bytes);
  McapReader reader;
  const auto got = reader.read_all(dir / "flipped.mcap", McapOrder::kFile);
  const auto& r = reader.report();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.bad_chunks, 1u);
  ASSERT_FALSE(r.issues.empty());
  EXPECT_EQ(r.issues[0].offset, chunk) << r.describe(dir / "flipped.mcap");
  EXPECT_LT(got.size(), all.size());
  EXPECT_GT(got.size(), 0u);
}

TEST(McapReader, CorruptLengthStopsWithOffset) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  const auto path = dir / "a.mcap";
  std::vector<McapMessage> all;
  ASSERT_NO_FATAL_FAILURE(write_and_read_back(path, McapCompression::kZstd, 4096, 100, all));
  const std::uint64_t second_chunk = [&] {
    for (const auto& m : all) {
      if (m.record_offset != all.front().record_offset) return m.record_offset;
    }
    return std::uint64_t{0};
  }();
  ASSERT_GT(second_chunk, 0u);
  std::string bytes = slurp(path);
  const std::uint64_t huge = std::uint64_t{1} << 50;
  std::memcpy(bytes.data() + second_chunk + 1, &huge, 8);
  spit(dir / "b.mcap", bytes);
  McapReader reader;
  const auto got = reader.read_all(dir / "b.mcap", McapOrder::kFile);
  const auto& r = reader.report();
  ASSERT_EQ(r.issues.size(), 1u) << r.describe(dir / "b.mcap");
  EXPECT_EQ(r.issues[0].offset, second_chunk);
  EXPECT_NE(r.issues[0].what.find("declares"), std::string::npos) << r.issues[0].what;
  std::size_t first_chunk_messages = 0;
  for (const auto& m : all) first_chunk_messages += m.record_offset == all.front().record_offset ? std::size_t{1} : std::size_t{0};
  EXPECT_EQ(got.size(), first_chunk_messages);
}

TEST(McapReader, WrongMagicAndNonFiles) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  const auto path = dir / "a.mcap";
  write_test_log(path, McapCompression::kNone, 4096, 20);
  std::string bytes = slurp(path);

  std::string head = bytes;
  head[1] = 'X';
  spit(dir / "head.mcap", head);
  McapReader reader;
  EXPECT_TRUE(reader.read_all(dir / "head.mcap").empty());
  ASSERT_EQ(reader.report().issues.size(), 1u);
  EXPECT_EQ(reader.report().issues[0].offset, 0u);
  EXPECT_NE(reader.report().issues[0].what.find("wrong magic"), std::string::npos);

  std::string tail = bytes;
  tail[tail.size() - 3] = 'X';
  spit(dir / "tail.mcap", tail);
  EXPECT_EQ(reader.read_all(dir / "tail.mcap").size(), 20u);
  ASSERT_EQ(reader.report().issues.size(), 1u) << reader.report().describe(dir / "tail.mcap");
  EXPECT_EQ(reader.report().issues[0].offset, bytes.size() - 8);
  EXPECT_NE(reader.report().issues[0].what.find("trailing magic"), std::string::npos);

  spit(dir / "extra.mcap", bytes + "junk");
  EXPECT_EQ(reader.read_all(dir / "extra.mcap").size(), 20u);
  EXPECT_FALSE(reader.report().ok());

  spit(dir / "text.mcap", "hello");
  EXPECT_TRUE(reader.read_all(dir / "text.mcap").empty());
  EXPECT_FALSE(reader.report().ok());
  EXPECT_TRUE(reader.read_all(dir / "missing.mcap").empty());
  ASSERT_EQ(reader.report().issues.size(), 1u);
  EXPECT_NE(reader.report().issues[0].what.find("cannot open"), std::string::npos);
}

TEST(McapReader, FlippedByteInSummaryIsASummaryCrcError) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  const auto path = dir / "a.mcap";
  write_test_log(path, McapCompression::kZstd, 4096, 50);
  std::string bytes = slurp(path);
  // A byte inside the last Summary Offset record's group_length (just before the Footer).
  const std::size_t footer = bytes.size() - 8 - mcap::kRecordPrefix - mcap::kFooterContent;
  bytes[footer - 2] = static_cast<char>(bytes[footer - 2] ^ 0x40);
  spit(dir / "b.mcap", bytes);
  McapReader reader;
  EXPECT_EQ(reader.read_all(dir / "b.mcap").size(), 50u);
  const std::string text = reader.report().describe(dir / "b.mcap");
  EXPECT_NE(text.find("summary CRC mismatch"), std::string::npos) << text;
  EXPECT_NE(text.find("offset " + std::to_string(footer)), std::string::npos) << text;
}

// Fuzz-like sweep: a flipped byte anywhere never crashes or throws.
TEST(McapReader, FlippedBytesAnywhereAreReportedNotThrown) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  const auto path = dir / "a.mcap";
  write_test_log(path, McapCompression::kZstd, 2048, 40);
  const std::string bytes = slurp(path);
  const std::size_t step = bytes.size() / 150 + 1;  // ~150 positions, every kind of record
  for (std::size_t at = 0; at < bytes.size(); at += step) {
    std::string b = bytes;
    b[at] = static_cast<char>(b[at] ^ 0xA5);
    spit(dir / "b.mcap", b);
    McapReader reader;
    EXPECT_NO_THROW(reader.read_all(dir / "b.mcap")) << at;
    EXPECT_FALSE(reader.report().ok()) << "flip at " << at << " went unnoticed";
  }
}

}  // namespace
}  // namespace carenav::hal

namespace carenav::hal {
namespace {

TEST(McapReader, MessageIndexesAreCheckedAgainstTheChunk) {
  const TempDir tmp;
  const auto& dir = tmp.path;
  const auto path = dir / "a.mcap";
  std::vector<McapMessage> all;
  ASSERT_NO_FATAL_FAILURE(write_and_read_back(path, McapCompression::kNone, 4096, 60, all));
  const std::uint64_t index_at = all.front().record_end;  // the first Message Index follows the chunk
  std::string bytes = slurp(path);
  ASSERT_EQ(static_cast<std::uint8_t>(bytes[index_at]), static_cast<std::uint8_t>(mcap::Op::kMessageIndex));
  const std::size_t time_at = index_at + mcap::kRecordPrefix + 2 + 4;
  bytes[time_at] = static_cast<char>(bytes[time_at] ^ 0x01);
  spit(dir / "b.mcap", bytes);
  McapReader reader;
  EXPECT_EQ(reader.read_all(dir / "b.mcap").size(), all.size()) << "messages do not depend on the index";
  const std::string text = reader.report().describe(dir / "b.mcap");
  EXPECT_NE(text.find("offset " + std::to_string(index_at) + ": Message Index for channel"), std::string::npos) << text;
  EXPECT_NE(text.find("matches no message"), std::string::npos) << text;
}

}  // namespace
}  // namespace carenav::hal
