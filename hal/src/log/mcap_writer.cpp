#include "carenav/hal/log/mcap_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <zstd.h>

#include "byte_io.hpp"
#include "carenav/hal/log/crc32.hpp"
#include "carenav/hal/log/mcap_format.hpp"

namespace carenav::hal {

using mcap::Op;
using mcap::put;
using mcap::put_string;

namespace {
constexpr std::uint8_t op(Op o) { return static_cast<std::uint8_t>(o); }
constexpr std::string_view compression_name(McapCompression c) { return c == McapCompression::kZstd ? "zstd" : ""; }
}  // namespace

void McapWriterOptions::validate(Validator& v) const {
  v.check(chunk_size >= 1024 && chunk_size <= (std::size_t{1} << 30), "chunk_size", chunk_size,
          "must be between 1024 and 1073741824 bytes");
  v.check(zstd_level >= 1 && zstd_level <= 19, "zstd_level", zstd_level, "must be between 1 and 19");
}

struct McapWriter::Zstd {
  ZSTD_CCtx* ctx = ZSTD_createCCtx();
  ~Zstd() { ZSTD_freeCCtx(ctx); }
};

McapWriter::McapWriter() = default;

McapWriter::~McapWriter() {
  if (file_ == nullptr) return;
  try {
    close();
  } catch (...) {
    // A destructor cannot report; callers that care call close() themselves.
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
  }
}

void McapWriter::fail(const std::string& what) const { throw std::runtime_error(path_.string() + ": " + what); }

void McapWriter::require_open(const char* what) const {
  if (file_ == nullptr) throw std::logic_error(std::string("McapWriter::") + what + ": no file is open");
}

void McapWriter::open(const std::filesystem::path& path, const McapWriterOptions& options) {
  if (file_ != nullptr) throw std::logic_error("McapWriter::open: " + path_.string() + " is still open");
  Validator v;
  options.validate(v);
  throw_if_invalid(v, path.string());

  path_ = path;
  options_ = options;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) fail(std::string("cannot create: ") + std::strerror(errno));
  if (options_.compression == McapCompression::kZstd && !zstd_) {
    zstd_ = std::make_unique<Zstd>();
    if (zstd_->ctx == nullptr) fail("cannot create a zstd context");
  }
  position_ = 0;
  data_crc_ = kCrc32Init;
  schema_records_.clear();
  channel_records_.clear();
  channel_message_counts_.clear();
  metadata_.clear();
  chunk_.clear();
  chunk_.reserve(options_.chunk_size + 4096);
  chunk_index_.clear();
  chunk_messages_ = 0;
  chunks_.clear();
  chunk_index_offsets_.clear();
  message_count_ = 0;
  start_time_ = end_time_ = 0;

  write_raw(mcap::kMagic.data(), mcap::kMagic.size());
  scratch_.clear();
  put_string(scratch_, options_.profile);
  put_string(scratch_, options_.library);
  write_record(op(Op::kHeader), scratch_);
}

void McapWriter::write_raw(const void* data, std::size_t size) {
  if (size == 0) return;
  if (std::fwrite(data, 1, size, file_) != size) fail(std::string("write failed: ") + std::strerror(errno));
  data_crc_ = crc32_update(data_crc_, data, size);
  position_ += size;
}

void McapWriter::write_record(std::uint8_t opcode, std::span<const std::byte> content) {
  std::byte prefix[mcap::kRecordPrefix];
  const std::uint64_t n = content.size();
  std::memcpy(prefix, &opcode, 1);
  std::memcpy(prefix + 1, &n, 8);
  write_raw(prefix, sizeof prefix);
  write_raw(content.data(), content.size());
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  require_open("add_schema");
  if (schema_records_.size() >= 0xFFFF) throw std::invalid_argument("McapWriter::add_schema: too many schemas");
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::vector<std::byte> rec;
  put(rec, id);
  put_string(rec, name);
  put_string(rec, encoding);
  put_string(rec, data);
  write_record(op(Op::kSchema), rec);
  schema_records_.push_back(std::move(rec));
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic,
                                      std::string_view message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  require_open("add_channel");
  if (schema_id > schema_records_.size()) {
    throw std::invalid_argument("McapWriter::add_channel: unknown schema id " + std::to_string(schema_id) +
                                " for topic " + std::string(topic));
  }
  if (channel_records_.size() >= 0xFFFF) throw std::invalid_argument("McapWriter::add_channel: too many channels");
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  std::vector<std::byte> rec;
  put(rec, id);
  put(rec, schema_id);
  put_string(rec, topic);
  put_string(rec, message_encoding);
  const std::size_t map_at = rec.size();
  put(rec, std::uint32_t{0});
  for (const auto& [k, v] : metadata) {
    put_string(rec, k);
    put_string(rec, v);
  }
  mcap::patch_u32(rec, map_at, static_cast<std::uint32_t>(rec.size() - map_at - 4));
  write_record(op(Op::kChannel), rec);
  channel_records_.push_back(std::move(rec));
  channel_message_counts_.push_back(0);
  chunk_index_.emplace_back();
  return id;
}

void McapWriter::add_metadata(std::string_view name, const std::map<std::string, std::string>& metadata) {
  require_open("add_metadata");
  close_chunk();  // Metadata records live outside chunks
  std::vector<std::byte> rec;
  put_string(rec, name);
  const std::size_t map_at = rec.size();
  put(rec, std::uint32_t{0});
  for (const auto& [k, v] : metadata) {
    put_string(rec, k);
    put_string(rec, v);
  }
  mcap::patch_u32(rec, map_at, static_cast<std::uint32_t>(rec.size() - map_at - 4));
  const std::uint64_t at = position_;
  write_record(op(Op::kMetadata), rec);
  metadata_.push_back({at, position_ - at, std::string(name)});
}

void McapWriter::write(std::uint16_t channel_id, std::uint32_t sequence, TimeNs log_time_ns, TimeNs publish_time_ns,
                       std::span<const std::byte> data) {
  require_open("write");
  if (channel_id == 0 || channel_id > channel_records_.size()) {
    throw std::invalid_argument("McapWriter::write: unknown channel id " + std::to_string(channel_id));
  }
  if (log_time_ns < 0 || publish_time_ns < 0) {
    throw std::invalid_argument("McapWriter::write: negative time " + std::to_string(log_time_ns) + " ns");
  }
  const auto log_time = static_cast<std::uint64_t>(log_time_ns);
  const std::uint64_t offset = chunk_.size();
  mcap::put_record_prefix(chunk_, op(Op::kMessage), mcap::kMessageFixed + data.size());
  put(chunk_, channel_id);
  put(chunk_, sequence);
  put(chunk_, log_time);
  put(chunk_, static_cast<std::uint64_t>(publish_time_ns));
  mcap::put_bytes(chunk_, data.data(), data.size());

  chunk_index_[channel_id - 1u].emplace_back(log_time, offset);
  if (chunk_messages_ == 0) {
    chunk_start_ = chunk_end_ = log_time;
  } else {
    chunk_start_ = std::min(chunk_start_, log_time);
    chunk_end_ = std::max(chunk_end_, log_time);
  }
  if (message_count_ == 0) {
    start_time_ = end_time_ = log_time;
  } else {
    start_time_ = std::min(start_time_, log_time);
    end_time_ = std::max(end_time_, log_time);
  }
  ++chunk_messages_;
  ++message_count_;
  ++channel_message_counts_[channel_id - 1u];
  if (chunk_.size() >= options_.chunk_size) close_chunk();
}

void McapWriter::close_chunk() {
  if (chunk_messages_ == 0) return;
  const std::uint32_t crc = crc32(chunk_.data(), chunk_.size());
  std::span<const std::byte> payload(chunk_);
  if (options_.compression == McapCompression::kZstd) {
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compressCCtx(zstd_->ctx, compressed_.data(), compressed_.size(), chunk_.data(),
                                            chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n) != 0u) fail(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
    payload = std::span<const std::byte>(compressed_.data(), n);
  }
  const std::string_view compression = compression_name(options_.compression);

  ChunkInfo info;
  info.start_time = chunk_start_;
  info.end_time = chunk_end_;
  info.offset = position_;
  info.compressed_size = payload.size();
  info.uncompressed_size = chunk_.size();

  scratch_.clear();
  const std::uint64_t content = 8 + 8 + 8 + 4 + 4 + compression.size() + 8 + payload.size();
  mcap::put_record_prefix(scratch_, op(Op::kChunk), content);
  put(scratch_, chunk_start_);
  put(scratch_, chunk_end_);
  put(scratch_, static_cast<std::uint64_t>(chunk_.size()));
  put(scratch_, crc);
  put_string(scratch_, compression);
  put(scratch_, static_cast<std::uint64_t>(payload.size()));
  write_raw(scratch_.data(), scratch_.size());
  write_raw(payload.data(), payload.size());
  info.length = position_ - info.offset;

  // One Message Index per channel that has messages here, entries in log-time order.
  info.index_offset = position_;
  info.first_index = chunk_index_offsets_.size();
  for (std::size_t c = 0; c < chunk_index_.size(); ++c) {
    auto& entries = chunk_index_[c];
    if (entries.empty()) continue;
    std::sort(entries.begin(), entries.end());
    const auto channel = static_cast<std::uint16_t>(c + 1);
    chunk_index_offsets_.emplace_back(channel, position_);
    scratch_.clear();
    const std::uint64_t array_bytes = entries.size() * 16;
    mcap::put_record_prefix(scratch_, op(Op::kMessageIndex), 2 + 4 + array_bytes);
    put(scratch_, channel);
    put(scratch_, static_cast<std::uint32_t>(array_bytes));
    for (const auto& [t, off] : entries) {
      put(scratch_, t);
      put(scratch_, off);
    }
    write_raw(scratch_.data(), scratch_.size());
    entries.clear();
  }
  info.index_count = chunk_index_offsets_.size() - info.first_index;
  info.index_length = position_ - info.index_offset;
  chunks_.push_back(info);
  if (std::fflush(file_) != 0) fail(std::string("flush failed: ") + std::strerror(errno));

  chunk_.clear();
  chunk_messages_ = 0;
}

void McapWriter::flush() {
  require_open("flush");
  close_chunk();
  if (std::fflush(file_) != 0) fail(std::string("flush failed: ") + std::strerror(errno));
}

void McapWriter::close() {
  if (file_ == nullptr) return;
  try {
    finish();
  } catch (...) {
    // Leave nothing half-open: a retry would append to a broken file.
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

void McapWriter::finish() {
  close_chunk();

  std::vector<std::byte> rec;
  put(rec, crc32_final(data_crc_));
  write_record(op(Op::kDataEnd), rec);

  // Summary section, built in memory so its CRC and group offsets are simple.
  const std::uint64_t summary_start = position_;
  std::vector<std::byte> summary;
  struct Group {
    Op op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Op o, auto&& body) {
    const std::size_t before = summary.size();
    body();
    if (summary.size() > before) groups.push_back({o, summary_start + before, summary.size() - before});
  };
  auto record = [&](Op o, const std::vector<std::byte>& content) {
    mcap::put_record_prefix(summary, op(o), content.size());
    mcap::put_bytes(summary, content.data(), content.size());
  };
  group(Op::kSchema, [&] {
    for (const auto& s : schema_records_) record(Op::kSchema, s);
  });
  group(Op::kChannel, [&] {
    for (const auto& c : channel_records_) record(Op::kChannel, c);
  });
  group(Op::kStatistics, [&] {
    rec.clear();
    put(rec, message_count_);
    put(rec, static_cast<std::uint16_t>(schema_records_.size()));
    put(rec, static_cast<std::uint32_t>(channel_records_.size()));
    put(rec, std::uint32_t{0});  // attachments
    put(rec, static_cast<std::uint32_t>(metadata_.size()));
    put(rec, static_cast<std::uint32_t>(chunks_.size()));
    put(rec, start_time_);
    put(rec, end_time_);
    put(rec, static_cast<std::uint32_t>(channel_message_counts_.size() * 10));
    for (std::size_t c = 0; c < channel_message_counts_.size(); ++c) {
      put(rec, static_cast<std::uint16_t>(c + 1));
      put(rec, channel_message_counts_[c]);
    }
    record(Op::kStatistics, rec);
  });
  group(Op::kMetadataIndex, [&] {
    for (const auto& m : metadata_) {
      rec.clear();
      put(rec, m.offset);
      put(rec, m.length);
      put_string(rec, m.name);
      record(Op::kMetadataIndex, rec);
    }
  });
  group(Op::kChunkIndex, [&] {
    const std::string_view compression = compression_name(options_.compression);
    for (const auto& c : chunks_) {
      rec.clear();
      put(rec, c.start_time);
      put(rec, c.end_time);
      put(rec, c.offset);
      put(rec, c.length);
      put(rec, static_cast<std::uint32_t>(c.index_count * 10));
      for (std::size_t i = c.first_index; i < c.first_index + c.index_count; ++i) {
        put(rec, chunk_index_offsets_[i].first);
        put(rec, chunk_index_offsets_[i].second);
      }
      put(rec, c.index_length);
      put_string(rec, compression);
      put(rec, c.compressed_size);
      put(rec, c.uncompressed_size);
      record(Op::kChunkIndex, rec);
    }
  });
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& g : groups) {
    rec.clear();
    put(rec, op(g.op));
    put(rec, g.start);
    put(rec, g.length);
    record(Op::kSummaryOffset, rec);
  }
  // Footer: the summary CRC covers the summary up to and including summary_offset_start.
  mcap::put_record_prefix(summary, op(Op::kFooter), mcap::kFooterContent);
  put(summary, summary_start);
  put(summary, summary_offset_start);
  put(summary, crc32(summary.data(), summary.size()));
  write_raw(summary.data(), summary.size());
  write_raw(mcap::kMagic.data(), mcap::kMagic.size());

  std::FILE* f = file_;
  file_ = nullptr;
  const bool flush_ok = std::fflush(f) == 0;
  const int flush_errno = errno;
  if (std::fclose(f) != 0 || !flush_ok) {
    fail(std::string("close failed: ") + std::strerror(flush_ok ? errno : flush_errno));
  }
}

}  // namespace carenav::hal
