#pragma once
// TCP client for a URG/UTM-style laser speaking SCIP 2.0 over Ethernet: a thin
// non-blocking socket around ScipSession (which holds all protocol logic).
// Host time is CLOCK_MONOTONIC.
//
// Failure handling: a refused or timed-out connect, a dropped connection, a
// start-up reply timeout, an error status or a stall (no scan for stall_periods
// scan periods) closes the socket; the next attempt waits backoff_initial_s,
// multiplied by backoff_factor per further failure up to backoff_max_s, and the
// delay returns to backoff_initial_s once a scan arrives.
#include <cstdint>

#include "carenav/core/time.hpp"
#include "carenav/hal/laser/scip_session.hpp"

namespace carenav::hal::laser {

class ScipClient {
 public:
  enum class Link : std::uint8_t { kDisconnected, kConnecting, kConnected };

  /// Validates (ConfigError) and preallocates; connects on the first poll(). Not real-time safe.
  explicit ScipClient(ScipClientConfig cfg);
  ~ScipClient();
  ScipClient(const ScipClient&) = delete;
  ScipClient& operator=(const ScipClient&) = delete;

  /// One I/O step: connects when due, writes pending commands, waits up to
  /// timeout_ms for data, feeds it to the session (scans go to `sink`) and applies
  /// the timeout/stall rules. Does not allocate; makes system calls (socket,
  /// connect, poll, recv, send), so it belongs on the laser's device thread.
  void poll(int timeout_ms, ScanSink& sink);
  /// Closes the connection (the next poll reconnects when due). Not real-time safe.
  void close();

  Link link() const { return link_; }
  bool streaming() const { return link_ == Link::kConnected && session_.streaming(); }
  const ScipSession& session() const { return session_; }
  const ScipCounters& counters() const { return session_.counters(); }
  /// Delay before the next connection attempt after a failure, ns.
  TimeNs current_backoff() const { return backoff_; }
  static TimeNs now();

 private:
  void begin_connect(TimeNs now);
  void finish_connect(TimeNs now);
  void drop(TimeNs now, const char* reason);
  void flush();

  ScipSession session_;
  int fd_ = -1;
  Link link_ = Link::kDisconnected;
  TimeNs next_attempt_ = 0;
  TimeNs connect_started_ = 0;
  TimeNs backoff_ = 0;
  std::uint64_t scans_at_connect_ = 0;
  bool ever_connected_ = false;
};

}  // namespace carenav::hal::laser
