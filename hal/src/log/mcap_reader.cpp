#include "carenav/hal/log/mcap_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string_view>
#include <system_error>

#include <zstd.h>

#include "byte_io.hpp"
#include "carenav/hal/log/crc32.hpp"
#include "carenav/hal/log/mcap_format.hpp"

namespace carenav::hal {

using mcap::Cursor;
using mcap::Op;

namespace {

std::string hex(std::uint64_t v) {
  std::ostringstream os;
  os << "0x" << std::hex << v;
  return os.str();
}

std::string_view op_name(std::uint8_t op) {
  switch (static_cast<Op>(op)) {
    case Op::kHeader: return "Header";
    case Op::kFooter: return "Footer";
    case Op::kSchema: return "Schema";
    case Op::kChannel: return "Channel";
    case Op::kMessage: return "Message";
    case Op::kChunk: return "Chunk";
    case Op::kMessageIndex: return "Message Index";
    case Op::kChunkIndex: return "Chunk Index";
    case Op::kAttachment: return "Attachment";
    case Op::kAttachmentIndex: return "Attachment Index";
    case Op::kStatistics: return "Statistics";
    case Op::kMetadata: return "Metadata";
    case Op::kMetadataIndex: return "Metadata Index";
    case Op::kSummaryOffset: return "Summary Offset";
    case Op::kDataEnd: return "Data End";
  }
  return "unknown";
}

std::string record_name(std::uint8_t op) { return std::string(op_name(op)) + " record (opcode " + hex(op) + ")"; }

// A chunk claiming more than this uncompressed is taken as corrupt rather than allocated.
constexpr std::uint64_t kMaxChunkUncompressed = std::uint64_t{1} << 31;

}  // namespace

std::string McapReadReport::describe(const std::filesystem::path& path) const {
  std::string out;
  for (const auto& i : issues) {
    out += path.string() + ": offset " + std::to_string(i.offset) + ": " + i.what + "\n";
  }
  if (!complete && issues.empty()) out += path.string() + ": incomplete file\n";
  return out;
}

struct McapReader::State {
  std::FILE* file = nullptr;
  std::uint64_t pos = 0;
  std::vector<std::byte> record;        ///< content of the current top-level record, reused
  std::vector<std::byte> uncompressed;  ///< chunk records, reused
  std::uint32_t data_crc = kCrc32Init;
  std::uint32_t summary_crc = kCrc32Init;
  bool in_summary = false;
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> chunks_seen;  ///< (offset, length)
  bool have_stats = false;
  std::uint64_t stats_offset = 0, stats_messages = 0;
  std::uint32_t stats_chunks = 0;
  std::map<std::uint16_t, std::uint64_t> stats_channel_counts, channel_counts;
  struct IndexEntry {
    std::uint64_t at, offset, length;
  };
  std::vector<IndexEntry> chunk_indexes;

  ~State() {
    if (file != nullptr) std::fclose(file);
  }
};

McapReader::McapReader() = default;
McapReader::~McapReader() = default;

const McapChannelInfo* McapReader::channel(std::uint16_t id) const {
  const auto it = channels_.find(id);
  return it == channels_.end() ? nullptr : &it->second;
}
const McapSchemaInfo* McapReader::schema(std::uint16_t id) const {
  const auto it = schemas_.find(id);
  return it == schemas_.end() ? nullptr : &it->second;
}

namespace {

// Reads exactly n bytes; false at end of file or on an error.
bool read_exact(std::FILE* f, void* dst, std::size_t n) { return std::fread(dst, 1, n, f) == n; }

class Scanner {
 public:
  Scanner(McapReader::Callback cb, McapReadReport& report, std::map<std::uint16_t, McapSchemaInfo>& schemas,
          std::map<std::uint16_t, McapChannelInfo>& channels)
      : cb_(std::move(cb)), report_(report), schemas_(schemas), channels_(channels) {}

  void issue(std::uint64_t offset, std::string what) { report_.issues.push_back({offset, std::move(what)}); }

  // Schema, Channel and Message records, inside or outside chunks. `at` names the
  // top-level record for issues; [rec_start, rec_end) is what a message reports.
  // Returns false when the record is malformed.
  bool handle_basic(std::uint8_t op, std::span<const std::byte> content, std::uint64_t at, std::uint64_t rec_start,
                    std::uint64_t rec_end, const std::string& where) {
    Cursor c(content);
    switch (static_cast<Op>(op)) {
      case Op::kSchema: {
        McapSchemaInfo s;
        s.id = c.get<std::uint16_t>();
        s.name = c.get_string();
        s.encoding = c.get_string();
        s.data = c.get_string();
        if (!c.ok()) return malformed(at, where, op);
        if (s.id == 0) return true;  // invalid by the spec, ignored
        const auto [it, inserted] = schemas_.try_emplace(s.id, s);
        if (!inserted && (it->second.name != s.name || it->second.encoding != s.encoding || it->second.data != s.data)) {
          issue(at, where + "Schema " + std::to_string(s.id) + " differs from an earlier record with the same id");
        }
        return true;
      }
      case Op::kChannel: {
        McapChannelInfo ch;
        ch.id = c.get<std::uint16_t>();
        ch.schema_id = c.get<std::uint16_t>();
        ch.topic = c.get_string();
        ch.message_encoding = c.get_string();
        const auto map_bytes = c.get<std::uint32_t>();
        Cursor m(c.get_span(map_bytes));
        while (c.ok() && m.ok() && m.remaining() > 0) {
          std::string k(m.get_string());
          std::string v(m.get_string());
          if (m.ok()) ch.metadata.emplace(std::move(k), std::move(v));
        }
        if (!c.ok() || !m.ok()) return malformed(at, where, op);
        if (ch.schema_id != 0 && schemas_.count(ch.schema_id) == 0) {
          issue(at, where + "Channel " + std::to_string(ch.id) + " (" + ch.topic + ") refers to unknown schema " +
                        std::to_string(ch.schema_id));
        }
        const auto [it, inserted] = channels_.try_emplace(ch.id, ch);
        if (!inserted && (it->second.topic != ch.topic || it->second.schema_id != ch.schema_id ||
                          it->second.message_encoding != ch.message_encoding || it->second.metadata != ch.metadata)) {
          issue(at, where + "Channel " + std::to_string(ch.id) + " differs from an earlier record with the same id");
        }
        return true;
      }
      case Op::kMessage: {
        McapMessageView v;
        const auto channel_id = c.get<std::uint16_t>();
        v.sequence = c.get<std::uint32_t>();
        v.log_time = c.get<std::uint64_t>();
        v.publish_time = c.get<std::uint64_t>();
        if (!c.ok()) return malformed(at, where, op);
        v.data = c.rest();
        const auto it = channels_.find(channel_id);
        if (it == channels_.end()) {
          ++report_.skipped_messages;
          issue(at, where + "Message on unknown channel " + std::to_string(channel_id) + " skipped");
          return true;
        }
        v.channel = &it->second;
        const auto s = schemas_.find(it->second.schema_id);
        v.schema = s == schemas_.end() ? nullptr : &s->second;
        v.record_offset = rec_start;
        v.record_end = rec_end;
        ++report_.messages;
        ++channel_counts_[channel_id];
        if (cb_) cb_(v);
        return true;
      }
      default: return true;
    }
  }

  bool malformed(std::uint64_t at, const std::string& where, std::uint8_t op) {
    issue(at, where + record_name(op) + " is malformed: its fields run past its length");
    return false;
  }

  // Verifies and unpacks one chunk. Returns false when it was skipped.
  bool handle_chunk(std::span<const std::byte> content, std::uint64_t at, std::uint64_t end,
                    std::vector<std::byte>& buffer) {
    Cursor c(content);
    const auto start_time = c.get<std::uint64_t>();
    const auto end_time = c.get<std::uint64_t>();
    const auto usize = c.get<std::uint64_t>();
    const auto crc = c.get<std::uint32_t>();
    const std::string compression(c.get_string());
    const auto records_size = c.get<std::uint64_t>();
    const auto records = c.get_span(records_size);
    if (!c.ok()) return bad_chunk(at, "Chunk record is malformed: its fields run past its length");

    std::span<const std::byte> data;
    if (compression.empty()) {
      if (records.size() != usize) {
        return bad_chunk(at, "uncompressed Chunk holds " + std::to_string(records.size()) +
                                 " record bytes but declares " + std::to_string(usize));
      }
      data = records;
    } else if (compression == "zstd") {
      if (usize > kMaxChunkUncompressed) {
        return bad_chunk(at, "Chunk declares an implausible uncompressed size of " + std::to_string(usize));
      }
      buffer.resize(static_cast<std::size_t>(usize));
      const std::size_t n = ZSTD_decompress(buffer.data(), buffer.size(), records.data(), records.size());
      if (ZSTD_isError(n) != 0u) return bad_chunk(at, std::string("zstd decompression failed: ") + ZSTD_getErrorName(n));
      if (n != usize) {
        return bad_chunk(at, "zstd Chunk decompressed to " + std::to_string(n) + " bytes, declares " +
                                 std::to_string(usize));
      }
      data = buffer;
    } else {
      return bad_chunk(at, "unsupported chunk compression '" + compression + "'");
    }
    if (crc != 0) {
      const std::uint32_t computed = crc32(data.data(), data.size());
      if (computed != crc) {
        return bad_chunk(at, "Chunk CRC mismatch: stored " + hex(crc) + ", computed " + hex(computed) +
                                 " over its " + std::to_string(data.size()) + " uncompressed bytes");
      }
    }
    ++report_.chunks;
    last_chunk_.clear();
    last_chunk_at_ = at;
    last_chunk_valid_ = true;
    std::size_t p = 0;
    while (p < data.size()) {
      const std::string where = "in Chunk, at record offset " + std::to_string(p) + ": ";
      if (data.size() - p < mcap::kRecordPrefix) {
        issue(at, where + "truncated record header");
        return false;
      }
      const auto op = static_cast<std::uint8_t>(data[p]);
      std::uint64_t len = 0;
      std::memcpy(&len, data.data() + p + 1, 8);
      if (len > data.size() - p - mcap::kRecordPrefix) {
        issue(at, where + record_name(op) + " declares " + std::to_string(len) + " bytes, past the chunk end");
        return false;
      }
      const auto rec = data.subspan(p + mcap::kRecordPrefix, static_cast<std::size_t>(len));
      if (op == static_cast<std::uint8_t>(Op::kMessage) && rec.size() >= mcap::kMessageFixed) {
        std::uint64_t t = 0;
        std::memcpy(&t, rec.data() + 6, 8);
        if (t < start_time || t > end_time) {
          issue(at, where + "Message log time " + std::to_string(t) + " outside the chunk's [" +
                        std::to_string(start_time) + ", " + std::to_string(end_time) + "]");
        }
      }
      if (op == static_cast<std::uint8_t>(Op::kMessage) && rec.size() >= mcap::kMessageFixed) {
        ChunkMessage m{p, 0, 0};
        std::memcpy(&m.channel, rec.data(), 2);
        std::memcpy(&m.log_time, rec.data() + 6, 8);
        last_chunk_.push_back(m);
      }
      if (!handle_basic(op, rec, at, at, end, where)) {
        last_chunk_valid_ = false;
        return false;
      }
      p += mcap::kRecordPrefix + static_cast<std::size_t>(len);
    }
    return true;
  }

  // Checks a Message Index record against the chunk just read: every entry must
  // point at a message of that channel with that log time, and cover all of them.
  void check_message_index(std::span<const std::byte> content, std::uint64_t at) {
    if (!last_chunk_valid_) return;  // no chunk before it, or the chunk was skipped
    Cursor c(content);
    const auto channel = c.get<std::uint16_t>();
    const auto bytes = c.get<std::uint32_t>();
    Cursor entries(c.get_span(bytes));
    if (!c.ok()) return;
    indexed_channels_.push_back(channel);
    std::size_t n = 0;
    while (entries.remaining() >= 16) {
      const auto t = entries.get<std::uint64_t>();
      const auto off = entries.get<std::uint64_t>();
      const auto it = std::lower_bound(last_chunk_.begin(), last_chunk_.end(), off,
                                       [](const ChunkMessage& m, std::uint64_t o) { return m.offset < o; });
      if (it == last_chunk_.end() || it->offset != off || it->channel != channel || it->log_time != t) {
        issue(at, "Message Index for channel " + std::to_string(channel) + ": entry (time " + std::to_string(t) +
                      ", offset " + std::to_string(off) + ") matches no message of that channel in the chunk at " +
                      std::to_string(last_chunk_at_));
        return;
      }
      ++n;
    }
    const auto want = static_cast<std::size_t>(std::count_if(
        last_chunk_.begin(), last_chunk_.end(), [&](const ChunkMessage& m) { return m.channel == channel; }));
    if (n != want) {
      issue(at, "Message Index for channel " + std::to_string(channel) + " lists " + std::to_string(n) +
                    " messages, the chunk at " + std::to_string(last_chunk_at_) + " holds " + std::to_string(want));
    }
  }

  // Called at the first record after a chunk's Message Index run: when the chunk is
  // indexed at all, every channel in it must have its Message Index.
  void end_message_indexes() {
    if (last_chunk_valid_ && !indexed_channels_.empty()) {
      for (const auto& m : last_chunk_) {
        if (std::find(indexed_channels_.begin(), indexed_channels_.end(), m.channel) == indexed_channels_.end()) {
          issue(last_chunk_at_, "no Message Index for channel " + std::to_string(m.channel) + " after the chunk");
          indexed_channels_.push_back(m.channel);
        }
      }
    }
    last_chunk_valid_ = false;
    indexed_channels_.clear();
  }

  bool bad_chunk(std::uint64_t at, std::string what) {
    last_chunk_valid_ = false;
    ++report_.bad_chunks;
    issue(at, std::move(what) + "; chunk skipped");
    return false;
  }

  std::map<std::uint16_t, std::uint64_t>& channel_counts() { return channel_counts_; }

 private:
  McapReader::Callback cb_;
  McapReadReport& report_;
  std::map<std::uint16_t, McapSchemaInfo>& schemas_;
  std::map<std::uint16_t, McapChannelInfo>& channels_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  struct ChunkMessage {
    std::size_t offset;
    std::uint16_t channel;
    std::uint64_t log_time;
  };
  std::vector<ChunkMessage> last_chunk_;  ///< messages of the last chunk read, by offset
  std::uint64_t last_chunk_at_ = 0;
  bool last_chunk_valid_ = false;
  std::vector<std::uint16_t> indexed_channels_;
};

}  // namespace

const McapReadReport& McapReader::read(const std::filesystem::path& path, const Callback& on_message) {
  schemas_.clear();
  metadata_.clear();
  channels_.clear();
  report_ = McapReadReport{};
  state_ = std::make_unique<State>();
  State& st = *state_;
  Scanner sc(on_message, report_, schemas_, channels_);
  try {
    std::error_code ec;
    report_.file_size = std::filesystem::file_size(path, ec);
    st.file = ec ? nullptr : std::fopen(path.c_str(), "rb");
    if (st.file == nullptr) {
      sc.issue(0, std::string("cannot open: ") + (ec ? ec.message() : std::strerror(errno)));
      return report_;
    }
    const std::uint64_t size = report_.file_size;
    unsigned char magic[8];
    if (size < 8 || !read_exact(st.file, magic, 8)) {
      sc.issue(0, "file is " + std::to_string(size) + " bytes, shorter than the 8-byte MCAP magic");
      return report_;
    }
    if (std::memcmp(magic, mcap::kMagic.data(), 8) != 0) {
      sc.issue(0, "wrong magic: not an MCAP (major version 0) file");
      return report_;
    }
    st.data_crc = crc32_update(st.data_crc, magic, 8);
    st.pos = 8;
    report_.valid_end = 8;
    bool first = true;
    for (;;) {
      const std::uint64_t at = st.pos;
      const std::uint64_t left = size - at;
      if (left == 0) {
        sc.issue(at, st.in_summary ? "file ends without a Footer (truncated)"
                                   : "file ends without Data End and Footer (truncated, or the writer was not closed)");
        break;
      }
      unsigned char prefix[mcap::kRecordPrefix];
      if (left < mcap::kRecordPrefix || !read_exact(st.file, prefix, sizeof prefix)) {
        sc.issue(at, "truncated record header: " + std::to_string(left) + " bytes left, 9 needed");
        break;
      }
      const std::uint8_t op = prefix[0];
      std::uint64_t len = 0;
      std::memcpy(&len, prefix + 1, 8);
      if (len > left - mcap::kRecordPrefix) {
        sc.issue(at, record_name(op) + " declares " + std::to_string(len) + " content bytes but only " +
                         std::to_string(left - mcap::kRecordPrefix) + " remain (truncated, or a corrupt length)");
        break;
      }
      st.record.resize(static_cast<std::size_t>(len));
      if (!read_exact(st.file, st.record.data(), st.record.size())) {
        sc.issue(at, record_name(op) + ": read error");
        break;
      }
      const std::uint64_t end = at + mcap::kRecordPrefix + len;
      const std::span<const std::byte> content(st.record);
      if (first && op != static_cast<std::uint8_t>(Op::kHeader)) {
        sc.issue(at, "first record is a " + record_name(op) + ", not a Header");
        break;
      }
      first = false;
      const bool is_data_end = op == static_cast<std::uint8_t>(Op::kDataEnd);
      const bool is_footer = op == static_cast<std::uint8_t>(Op::kFooter);
      if (!st.in_summary && !is_data_end) {
        st.data_crc = crc32_update(st.data_crc, prefix, sizeof prefix);
        st.data_crc = crc32_update(st.data_crc, content.data(), content.size());
      }
      if (st.in_summary) {
        // The summary CRC covers the summary up to the Footer's summary_crc field.
        st.summary_crc = crc32_update(st.summary_crc, prefix, sizeof prefix);
        st.summary_crc = crc32_update(st.summary_crc, content.data(), is_footer ? std::min<std::size_t>(16, content.size())
                                                                               : content.size());
      }
      Cursor c(content);
      bool stop = false;
      if (op != static_cast<std::uint8_t>(Op::kMessageIndex)) sc.end_message_indexes();
      switch (static_cast<Op>(op)) {
        case Op::kSchema:
        case Op::kChannel:
        case Op::kMessage:
          stop = !sc.handle_basic(op, content, at, at, end, "");
          break;
        case Op::kChunk:
          if (st.in_summary) {
            sc.issue(at, "Chunk record in the summary section");
            break;
          }
          st.chunks_seen.emplace_back(at, end - at);
          sc.handle_chunk(content, at, end, st.uncompressed);
          break;
        case Op::kMessageIndex: {
          c.get<std::uint16_t>();
          const auto n = c.get<std::uint32_t>();
          c.get_span(n);
          if (!c.ok() || n % 16 != 0) {
            sc.issue(at, "Message Index record is malformed");
            stop = true;
          } else {
            sc.check_message_index(content, at);
          }
          break;
        }
        case Op::kDataEnd: {
          const auto stored = c.get<std::uint32_t>();
          if (!c.ok()) {
            sc.issue(at, "Data End record is malformed");
            stop = true;
            break;
          }
          const std::uint32_t computed = crc32_final(st.data_crc);
          if (stored != 0 && stored != computed) {
            sc.issue(at, "data section CRC mismatch: stored " + hex(stored) + ", computed " + hex(computed));
          } else if (stored != 0) {
            report_.data_crc_verified = true;
          }
          st.in_summary = true;
          st.summary_start = end;
          break;
        }
        case Op::kStatistics: {
          st.stats_messages = c.get<std::uint64_t>();
          c.get<std::uint16_t>();
          c.get<std::uint32_t>();
          c.get<std::uint32_t>();
          c.get<std::uint32_t>();
          st.stats_chunks = c.get<std::uint32_t>();
          c.get<std::uint64_t>();
          c.get<std::uint64_t>();
          const auto map_bytes = c.get<std::uint32_t>();
          Cursor m(c.get_span(map_bytes));
          while (c.ok() && m.ok() && m.remaining() > 0) {
            const auto id = m.get<std::uint16_t>();
            const auto n = m.get<std::uint64_t>();
            if (m.ok()) st.stats_channel_counts[id] = n;
          }
          if (!c.ok() || !m.ok()) {
            sc.issue(at, "Statistics record is malformed");
            stop = true;
            break;
          }
          st.have_stats = true;
          st.stats_offset = at;
          break;
        }
        case Op::kChunkIndex: {
          c.get<std::uint64_t>();
          c.get<std::uint64_t>();
          State::IndexEntry e{at, c.get<std::uint64_t>(), c.get<std::uint64_t>()};
          if (!c.ok()) {
            sc.issue(at, "Chunk Index record is malformed");
            stop = true;
            break;
          }
          st.chunk_indexes.push_back(e);
          break;
        }
        case Op::kMetadata: {
          McapMetadataInfo m;
          m.offset = at;
          m.name = c.get_string();
          const auto map_bytes = c.get<std::uint32_t>();
          Cursor mc(c.get_span(map_bytes));
          while (c.ok() && mc.ok() && mc.remaining() > 0) {
            std::string k(mc.get_string());
            std::string v(mc.get_string());
            if (mc.ok()) m.values.emplace(std::move(k), std::move(v));
          }
          if (!c.ok() || !mc.ok()) {
            sc.issue(at, "Metadata record is malformed");
            stop = true;
            break;
          }
          if (!st.in_summary) metadata_.push_back(std::move(m));
          break;
        }
        case Op::kSummaryOffset:
          if (st.summary_offset_start == 0) st.summary_offset_start = at;
          break;
        case Op::kFooter: {
          const auto summary_start = c.get<std::uint64_t>();
          const auto summary_offset_start = c.get<std::uint64_t>();
          const auto stored = c.get<std::uint32_t>();
          if (!c.ok() || len != mcap::kFooterContent) {
            sc.issue(at, "Footer record has length " + std::to_string(len) + ", not 20");
            stop = true;
            break;
          }
          if (!st.in_summary) {
            sc.issue(at, "Footer before Data End");
          } else {
            if (summary_start != 0 && summary_start != st.summary_start) {
              sc.issue(at, "Footer summary_start " + std::to_string(summary_start) + " but the summary starts at " +
                               std::to_string(st.summary_start));
            }
            if (summary_offset_start != 0 && summary_offset_start != st.summary_offset_start) {
              sc.issue(at, "Footer summary_offset_start " + std::to_string(summary_offset_start) +
                               " but the first Summary Offset record is at " + std::to_string(st.summary_offset_start));
            }
            const std::uint32_t computed = crc32_final(st.summary_crc);
            if (stored != 0 && stored != computed) {
              sc.issue(at, "summary CRC mismatch: stored " + hex(stored) + ", computed " + hex(computed));
            } else if (stored != 0) {
              report_.summary_crc_verified = true;
            }
          }
          unsigned char tail[8];
          if (size - end < 8 || !read_exact(st.file, tail, 8)) {
            sc.issue(end, "file ends inside the trailing magic (truncated)");
          } else if (std::memcmp(tail, mcap::kMagic.data(), 8) != 0) {
            sc.issue(end, "wrong trailing magic");
          } else if (size != end + 8) {
            sc.issue(end + 8, std::to_string(size - end - 8) + " unexpected bytes after the trailing magic");
          } else {
            report_.complete = true;
          }
          report_.valid_end = end;
          stop = true;
          break;
        }
        default:
          break;  // Header (checked above), attachments, metadata, indexes we do not use, unknown opcodes
      }
      if (stop && !is_footer) break;
      report_.valid_end = end;
      st.pos = end;
      if (is_footer) break;
    }

    // Cross-checks of the summary against what was read.
    if (report_.complete) {
      if (st.have_stats) {
        const std::uint64_t seen = report_.messages + report_.skipped_messages;
        if (st.stats_messages != seen) {
          sc.issue(st.stats_offset, "Statistics count " + std::to_string(st.stats_messages) +
                                        " messages, the chunks hold " + std::to_string(seen));
        }
        if (st.stats_chunks != st.chunks_seen.size()) {
          sc.issue(st.stats_offset, "Statistics count " + std::to_string(st.stats_chunks) + " chunks, the file holds " +
                                        std::to_string(st.chunks_seen.size()));
        }
        for (const auto& [id, n] : st.stats_channel_counts) {
          const auto it = sc.channel_counts().find(id);
          const std::uint64_t got = it == sc.channel_counts().end() ? 0 : it->second;
          if (got != n && report_.bad_chunks == 0) {
            sc.issue(st.stats_offset, "Statistics count " + std::to_string(n) + " messages on channel " +
                                          std::to_string(id) + ", read " + std::to_string(got));
          }
        }
      }
      for (const auto& e : st.chunk_indexes) {
        const auto it = std::find_if(st.chunks_seen.begin(), st.chunks_seen.end(),
                                     [&](const auto& ch) { return ch.first == e.offset; });
        if (it == st.chunks_seen.end() || it->second != e.length) {
          sc.issue(e.at, "Chunk Index points at offset " + std::to_string(e.offset) + " length " +
                             std::to_string(e.length) + ", where no such chunk is");
        }
      }
      if (!st.chunk_indexes.empty() && st.chunk_indexes.size() != st.chunks_seen.size()) {
        sc.issue(st.summary_start, std::to_string(st.chunk_indexes.size()) + " Chunk Index records for " +
                                       std::to_string(st.chunks_seen.size()) + " chunks");
      }
    }
  } catch (const std::exception& e) {
    sc.issue(st.pos, std::string("reader error: ") + e.what());
  }
  if (st.file != nullptr) {
    std::fclose(st.file);
    st.file = nullptr;
  }
  return report_;
}

std::vector<McapMessage> McapReader::read_all(const std::filesystem::path& path, McapOrder order) {
  std::vector<McapMessage> out;
  try {
    read(path, [&](const McapMessageView& v) {
      McapMessage m;
      m.channel_id = v.channel->id;
      m.sequence = v.sequence;
      m.log_time = v.log_time;
      m.publish_time = v.publish_time;
      m.data.assign(v.data.begin(), v.data.end());
      m.record_offset = v.record_offset;
      m.record_end = v.record_end;
      out.push_back(std::move(m));
    });
    if (order == McapOrder::kLogTime) {
      std::stable_sort(out.begin(), out.end(),
                       [](const McapMessage& a, const McapMessage& b) { return a.log_time < b.log_time; });
    }
  } catch (const std::exception& e) {
    report_.issues.push_back({report_.valid_end, std::string("reader error: ") + e.what()});
  }
  return out;
}

}  // namespace carenav::hal
