#pragma once
// MCAP reader for replay and for checking our own logs. It streams the file record
// by record and verifies everything it can: the magic at both ends, every record
// length, chunk CRCs (after zstd decompression), the data section CRC, the summary
// CRC, each Message Index against the chunk before it, the Statistics counts and
// the Chunk Index entries against the chunks read.
//
// Damage does not lose what comes before it: messages are delivered up to the
// first broken record, then reading stops with an issue naming the byte offset and
// what was wrong. A chunk whose CRC or decompression fails while its framing is
// intact is skipped and counted, and reading goes on after it. No exception
// escapes for bad input; every problem is an McapIssue.
//
// Not real-time safe (file I/O, allocation).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace carenav::hal {

struct McapSchemaInfo {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::string data;
};

struct McapChannelInfo {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  ///< 0 = no schema
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

/// A Metadata record (name and key/value map), in file order.
struct McapMetadataInfo {
  std::string name;
  std::map<std::string, std::string> values;
  std::uint64_t offset = 0;  ///< file offset of the record
};

/// One message as delivered by McapReader::read(); `data` and the pointers are
/// valid during the callback only.
struct McapMessageView {
  const McapChannelInfo* channel = nullptr;
  const McapSchemaInfo* schema = nullptr;  ///< nullptr for a channel without schema
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      ///< ns
  std::uint64_t publish_time = 0;  ///< ns
  std::span<const std::byte> data;
  std::uint64_t record_offset = 0;  ///< file offset of the enclosing Chunk (or of the Message record)
  std::uint64_t record_end = 0;     ///< file offset just past that record
};

/// An owned copy of a message (McapReader::read_all).
struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::vector<std::byte> data;
  std::uint64_t record_offset = 0;
  std::uint64_t record_end = 0;
};

struct McapIssue {
  std::uint64_t offset = 0;  ///< byte offset in the file of the record (or byte) at fault
  std::string what;
};

struct McapReadReport {
  std::uint64_t file_size = 0;
  std::uint64_t messages = 0;          ///< delivered
  std::uint64_t skipped_messages = 0;  ///< unknown channel
  std::uint64_t chunks = 0;            ///< read and verified
  std::uint64_t bad_chunks = 0;        ///< CRC, decompression or framing failure: skipped
  std::uint64_t valid_end = 0;         ///< offset up to which the records parsed (the damage, if any)
  bool complete = false;               ///< Footer and trailing magic read
  bool data_crc_verified = false;      ///< Data End held a CRC and it matched
  bool summary_crc_verified = false;   ///< Footer held a CRC and it matched
  std::vector<McapIssue> issues;

  /// No issue and the file is complete.
  bool ok() const { return complete && issues.empty(); }
  /// Every issue, one per line: "<path>: offset <n>: <what>".
  std::string describe(const std::filesystem::path& path) const;
};

enum class McapOrder { kFile, kLogTime };

class McapReader {
 public:
  using Callback = std::function<void(const McapMessageView&)>;

  McapReader();
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  /// Reads `path` from start to end, calling `on_message` for each message in file
  /// order. Returns the report (also kept in report()). Never throws for bad input.
  const McapReadReport& read(const std::filesystem::path& path, const Callback& on_message);

  /// Reads every message into memory, in file order or in log-time order (stable:
  /// equal times keep file order). Issues go to report() as for read().
  std::vector<McapMessage> read_all(const std::filesystem::path& path, McapOrder order = McapOrder::kLogTime);

  const McapReadReport& report() const { return report_; }
  /// Schemas and channels seen (data and summary sections), by id.
  const std::map<std::uint16_t, McapSchemaInfo>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, McapChannelInfo>& channels() const { return channels_; }
  /// Metadata records of the data section, in file order (read up to the damage, if any).
  const std::vector<McapMetadataInfo>& metadata() const { return metadata_; }
  const McapChannelInfo* channel(std::uint16_t id) const;
  const McapSchemaInfo* schema(std::uint16_t id) const;

 private:
  struct State;
  std::map<std::uint16_t, McapSchemaInfo> schemas_;
  std::map<std::uint16_t, McapChannelInfo> channels_;
  std::vector<McapMetadataInfo> metadata_;
  McapReadReport report_;
  std::unique_ptr<State> state_;
};

}  // namespace carenav::hal
