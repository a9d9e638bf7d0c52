#pragma once
// MCAP log writer (https://mcap.dev/spec). Messages go into chunks (zstd or
// uncompressed), each chunk followed by its Message Index records; close() adds
// Data End (data section CRC), the summary (schemas, channels, statistics, chunk
// indexes), Summary Offsets, the Footer (summary CRC) and the trailing magic.
//
// Crash behaviour: Schema and Channel records go to the data section as they are
// added; a chunk and its indexes are written and flushed whole. A process that
// dies leaves a file whose every complete chunk is readable (McapReader reports the
// missing end); only the chunk being filled is lost.
//
// Not real-time safe: it runs on the log writer thread. After the first chunk the
// steady state does not allocate (chunk, compression and index buffers are reused),
// except when a message is larger than any seen before.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"

namespace carenav::hal {

enum class McapCompression { kNone, kZstd };

struct McapWriterOptions {
  McapCompression compression = McapCompression::kZstd;
  std::size_t chunk_size = 1u << 20;  ///< bytes of uncompressed records after which a chunk is closed; 1 KiB..1 GiB
  int zstd_level = 3;                 ///< 1 (fast) .. 19 (small); 3 is zstd's default
  std::string profile;                ///< Header profile; "" = none (our messages are plain JSON)
  std::string library = "carenav";    ///< Header library string

  void validate(Validator& v) const;
};

class McapWriter {
 public:
  McapWriter();
  ~McapWriter();  ///< closes an open file; errors are lost there, so call close() yourself
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Creates (truncates) `path` and writes the magic and Header. Throws ConfigError
  /// for invalid options ("<path>: chunk_size = 0: ..."), std::runtime_error
  /// "<path>: cannot create: <reason>" when the file cannot be created, and
  /// std::logic_error when a file is already open.
  void open(const std::filesystem::path& path, const McapWriterOptions& options = {});

  /// Registers a schema (e.g. name "foxglove.LaserScan", encoding "jsonschema")
  /// and returns its id (1, 2, ...). Throws std::logic_error when not open,
  /// std::runtime_error on a write error.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);

  /// Registers a channel (schema_id 0 = no schema) and returns its id (1, 2, ...).
  /// Throws std::invalid_argument for an unknown schema id.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});

  /// Writes a Metadata record (e.g. the run's configuration) to the data section,
  /// outside any chunk, so it survives damage to later chunks; the summary indexes
  /// it. Closes the chunk being filled first. Throws as add_schema.
  void add_metadata(std::string_view name, const std::map<std::string, std::string>& metadata);

  /// Appends one message. Times are ns since the log's epoch and must be >= 0.
  /// Throws std::invalid_argument for an unknown channel or a negative time,
  /// std::runtime_error on a write or compression error.
  void write(std::uint16_t channel_id, std::uint32_t sequence, TimeNs log_time_ns, TimeNs publish_time_ns,
             std::span<const std::byte> data);
  void write(std::uint16_t channel_id, std::uint32_t sequence, TimeNs log_time_ns, TimeNs publish_time_ns,
             std::string_view data) {
    write(channel_id, sequence, log_time_ns, publish_time_ns, std::as_bytes(std::span(data.data(), data.size())));
  }

  /// Closes the current chunk (if any) and flushes it to the file.
  void flush();
  /// Finishes the file (last chunk, summary, footer, magic) and closes it. Throws
  /// std::runtime_error naming the path when writing or closing fails. No-op when
  /// nothing is open.
  void close();

  bool is_open() const { return file_ != nullptr; }
  std::uint64_t message_count() const { return message_count_; }
  std::uint32_t chunk_count() const { return static_cast<std::uint32_t>(chunks_.size()); }
  std::uint64_t bytes_written() const { return position_; }

 private:
  struct ChunkInfo {
    std::uint64_t start_time = 0, end_time = 0, offset = 0, length = 0;
    std::uint64_t index_offset = 0, index_length = 0;
    std::uint64_t compressed_size = 0, uncompressed_size = 0;
    std::size_t first_index = 0, index_count = 0;  ///< into chunk_index_offsets_
  };
  struct Zstd;

  void write_raw(const void* data, std::size_t size);
  void write_record(std::uint8_t op, std::span<const std::byte> content);
  void close_chunk();
  void finish();
  void require_open(const char* what) const;
  [[noreturn]] void fail(const std::string& what) const;

  std::filesystem::path path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  std::unique_ptr<Zstd> zstd_;
  std::uint64_t position_ = 0;
  std::uint32_t data_crc_ = 0;

  std::vector<std::vector<std::byte>> schema_records_;   ///< content of each Schema record, by id - 1
  std::vector<std::vector<std::byte>> channel_records_;  ///< content of each Channel record, by id - 1
  std::vector<std::uint64_t> channel_message_counts_;    ///< by channel id - 1
  struct MetadataInfo {
    std::uint64_t offset = 0, length = 0;
    std::string name;
  };
  std::vector<MetadataInfo> metadata_;  ///< for the Metadata Index records

  // The chunk being filled.
  std::vector<std::byte> chunk_;       ///< uncompressed records
  std::vector<std::byte> compressed_;  ///< compression output, reused
  std::vector<std::byte> scratch_;     ///< record encoding, reused
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  ///< per channel: (log time, offset)
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::size_t chunk_messages_ = 0;

  std::vector<ChunkInfo> chunks_;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> chunk_index_offsets_;
  std::uint64_t message_count_ = 0;
  std::uint64_t start_time_ = 0, end_time_ = 0;
};

}  // namespace carenav::hal
