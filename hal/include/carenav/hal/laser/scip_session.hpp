#pragma once
// The SCIP 2.0 protocol state machine of one connection, free of I/O: it queues
// the commands to send, consumes received bytes and emits LaserScans. Time is
// passed in (host CLOCK_MONOTONIC in the client, anything in tests).
//
// Start-up: [SCIP2.0] → QT → [VV] → PP (geometry from the device) → MD (continuous
// 3-character scans). Each MD data reply becomes one LaserScan.
//
// Device time → host time: the device stamps scans with a 24-bit millisecond
// counter. It is unwrapped (a step back is a wrap of 2^24 ms) and mapped as
// host = device + offset. The offset is the minimum over scans of
// (host receive time − device time): the transport only adds delay, so the
// smallest difference is the best estimate. To follow clock drift the offset may
// rise by at most clock_drift_ppm of the elapsed device time per scan and falls at
// once when a faster delivery is seen. A new connection starts a new estimate.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "carenav/core/samples.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/laser/scip_codec.hpp"
#include "carenav/hal/laser/scip_stream.hpp"

namespace carenav::hal::laser {

struct ScipClientConfig {
  std::string host = "127.0.0.1";
  int port = 10940;                  ///< UTM-30LX-EW default
  bool switch_to_scip2 = true;       ///< send "SCIP2.0" first (URG-04LX shipped in SCIP 1.1 mode)
  bool query_version = true;         ///< send VV and keep the vendor/product/firmware/serial
  int start_step = -1;               ///< first step; −1: AMIN from PP
  int end_step = -1;                 ///< last step; −1: AMAX from PP
  int cluster = 1;                   ///< steps merged per beam, 1..99
  int scan_interval = 0;             ///< scans skipped between two sent, 0..9
  int max_beams = 2048;              ///< scan buffer capacity (preallocated)
  int buffer_bytes = 32768;          ///< stream buffer (one reply must fit)
  double connect_timeout_s = 2.0;    ///< s, TCP connect
  double reply_timeout_s = 2.0;      ///< s, each start-up reply
  int stall_periods = 5;             ///< no scan for this many scan periods → reconnect
  double backoff_initial_s = 0.1;    ///< s, first reconnect delay
  double backoff_factor = 2.0;       ///< delay multiplier per failed attempt
  double backoff_max_s = 5.0;        ///< s, delay cap
  double clock_drift_ppm = 200.0;    ///< allowed rise of the time offset per elapsed device time

  void validate(Validator& v) const;
};

/// Counters kept over the whole life of a client (all connections).
struct ScipCounters {
  std::uint64_t scans = 0;            ///< LaserScans emitted
  std::uint64_t replies = 0;          ///< replies decoded without error
  std::uint64_t corrupt_replies = 0;  ///< replies rejected by the decoder (any reason)
  std::uint64_t checksum_errors = 0;  ///< of which: a line's checksum was wrong
  std::uint64_t status_errors = 0;    ///< replies with an error status
  std::uint64_t unexpected_replies = 0;  ///< well-formed replies nobody asked for (ignored)
  std::uint64_t overflows = 0;        ///< replies larger than the stream buffer
  std::uint64_t timestamp_wraps = 0;  ///< 24-bit device counter wraps seen
  std::uint64_t stalls = 0;           ///< streaming stopped for stall_periods
  std::uint64_t timeouts = 0;         ///< start-up replies that did not come
  std::uint64_t connects = 0;         ///< TCP connections made
  std::uint64_t reconnects = 0;       ///< connections after the first
  std::uint64_t connect_failures = 0; ///< TCP connects refused or timed out
  std::uint64_t disconnects = 0;      ///< connections lost or closed after a failure
  std::uint64_t bytes_received = 0;
  ScipError last_decode_error;        ///< the most recent decoder rejection
  std::array<char, 96> last_error{};  ///< the most recent problem of any kind, as text
};

struct ScipDeviceInfo {
  std::array<char, 64> vendor{}, product{}, firmware{}, protocol{}, serial{};
};

/// Receives decoded scans. Called from ScipSession::receive.
class ScanSink {
 public:
  virtual ~ScanSink() = default;
  virtual void on_scan(const LaserScan& scan) = 0;
};

class ScipSession {
 public:
  enum class State : std::uint8_t { kIdle, kStarting, kStreaming, kFailed };

  /// Validates (ConfigError) and preallocates every buffer. Not real-time safe.
  explicit ScipSession(ScipClientConfig cfg);

  /// A new connection at `now`: clears the stream and queues the start-up commands. Real-time safe.
  void start(TimeNs now);
  /// Bytes to send; call consumed(n) after writing n of them. Real-time safe.
  std::string_view output() const { return {out_.data(), out_len_}; }
  void consumed(std::size_t n);
  /// Feeds received bytes (any segmentation) at host time `now`; scans go to `sink`. Real-time safe.
  void receive(std::string_view bytes, TimeNs now, ScanSink& sink);
  /// Applies the start-up reply timeout and the stall rule; false once failed. Real-time safe.
  bool check(TimeNs now);
  /// Marks the session failed with a reason (e.g. the connection dropped). Real-time safe.
  void fail(const char* reason);

  State state() const { return state_; }
  bool streaming() const { return state_ == State::kStreaming; }
  bool failed() const { return state_ == State::kFailed; }
  /// Time of the last emitted scan's arrival (host), or of start() before the first one.
  TimeNs last_progress() const { return last_progress_; }
  /// Scans emitted on this connection.
  std::uint64_t session_scans() const { return session_scans_; }
  const ScipGeometry& geometry() const { return geometry_; }
  const ScipDeviceInfo& device_info() const { return info_; }
  /// The MD command sent (valid once streaming).
  const ScipScanCommand& scan_command() const { return md_; }
  /// Host time offset (host − device) currently applied, ns.
  TimeNs time_offset() const { return offset_; }
  const ScipCounters& counters() const { return counters_; }
  ScipCounters& counters() { return counters_; }
  const ScipClientConfig& config() const { return cfg_; }
  /// Period between two sent scans from PP's SCAN and the interval.
  TimeNs scan_period() const;

 private:
  void on_reply(std::string_view bytes, TimeNs now, ScanSink& sink);
  void on_scan_reply(const ScipReply& r, TimeNs now, ScanSink& sink);
  void queue(std::string_view command);
  void expect(std::string_view command, TimeNs now);
  TimeNs map_time(std::uint32_t device_ms, TimeNs now);
  void note(const char* what);

  ScipClientConfig cfg_;
  ScipStreamParser stream_;
  std::vector<std::uint32_t> values_;
  LaserScan scan_;
  std::array<char, 256> out_{};
  std::size_t out_len_ = 0;
  State state_ = State::kIdle;
  std::array<char, 8> expected_{};  ///< command whose reply we wait for during start-up
  TimeNs expect_since_ = 0;
  TimeNs last_progress_ = 0;
  std::uint64_t session_scans_ = 0;
  ScipGeometry geometry_;
  ScipDeviceInfo info_;
  ScipScanCommand md_;
  char md_line_[32] = {};
  // device clock mapping
  bool have_offset_ = false;
  std::uint32_t last_raw_ms_ = 0;
  std::int64_t unwrapped_ms_ = 0;
  TimeNs offset_ = 0;
  std::uint64_t seq_ = 0;
  ScipCounters counters_;
};

}  // namespace carenav::hal::laser
