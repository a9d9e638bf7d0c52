#include "carenav/hal/laser/scip_session.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <span>

namespace carenav::hal::laser {
namespace {

void copy_text(std::array<char, 64>& dst, std::string_view src) {
  const std::size_t n = std::min(src.size(), dst.size() - 1);
  std::memcpy(dst.data(), src.data(), n);
  dst[n] = '\0';
}

}  // namespace

void ScipClientConfig::validate(Validator& v) const {
  v.check(!host.empty(), "host", host, "must not be empty");
  v.check(port > 0 && port < 65536, "port", port, "must be in 1..65535");
  v.check(start_step >= -1 && start_step < 10000, "start_step", start_step, "must be -1 (AMIN) or a step 0..9999");
  v.check(end_step >= -1 && end_step < 10000, "end_step", end_step, "must be -1 (AMAX) or a step 0..9999");
  v.check(start_step < 0 || end_step < 0 || start_step <= end_step, "end_step", end_step, "must be >= start_step");
  v.check(cluster >= 1 && cluster <= 99, "cluster", cluster, "must be in 1..99");
  v.check(scan_interval >= 0 && scan_interval <= 9, "scan_interval", scan_interval, "must be in 0..9");
  v.check(max_beams >= 1 && max_beams <= 10000, "max_beams", max_beams, "must be in 1..10000");
  v.check(buffer_bytes >= 1024 && buffer_bytes <= (1 << 24), "buffer_bytes", buffer_bytes, "must be in 1 KiB..16 MiB");
  v.check(connect_timeout_s > 0.0 && connect_timeout_s <= 60.0, "connect_timeout_s", connect_timeout_s, "must be in (0, 60]");
  v.check(reply_timeout_s > 0.0 && reply_timeout_s <= 60.0, "reply_timeout_s", reply_timeout_s, "must be in (0, 60]");
  v.check(stall_periods >= 1 && stall_periods <= 1000, "stall_periods", stall_periods, "must be in 1..1000");
  v.check(backoff_initial_s > 0.0 && backoff_initial_s <= backoff_max_s, "backoff_initial_s", backoff_initial_s,
          "must be in (0, backoff_max_s]");
  v.check(backoff_factor >= 1.0 && backoff_factor <= 10.0, "backoff_factor", backoff_factor, "must be in [1, 10]");
  v.check(backoff_max_s > 0.0 && backoff_max_s <= 600.0, "backoff_max_s", backoff_max_s, "must be in (0, 600]");
  v.check(clock_drift_ppm >= 0.0 && clock_drift_ppm <= 1e5, "clock_drift_ppm", clock_drift_ppm, "must be in [0, 1e5]");
}

ScipSession::ScipSession(ScipClientConfig cfg)
    : cfg_(std::move(cfg)), stream_(static_cast<std::size_t>(std::clamp(cfg_.buffer_bytes, 1024, 1 << 24))) {
  Validator v;
  cfg_.validate(v);
  throw_if_invalid(v, "laser client");
  values_.resize(static_cast<std::size_t>(cfg_.max_beams));
  scan_.ranges.reserve(static_cast<std::size_t>(cfg_.max_beams));
}

void ScipSession::note(const char* what) {
  std::snprintf(counters_.last_error.data(), counters_.last_error.size(), "%s", what);
}

void ScipSession::queue(std::string_view command) {
  if (out_len_ + command.size() + 1 > out_.size()) return;  // cannot happen: one command at a time
  std::memcpy(out_.data() + out_len_, command.data(), command.size());
  out_len_ += command.size();
  out_[out_len_++] = '\n';
}

void ScipSession::expect(std::string_view command, TimeNs now) {
  const std::size_t n = std::min(command.size(), expected_.size() - 1);
  std::memcpy(expected_.data(), command.data(), n);
  expected_[n] = '\0';
  expect_since_ = now;
  queue(command);
}

void ScipSession::start(TimeNs now) {
  stream_.clear();
  out_len_ = 0;
  state_ = State::kStarting;
  session_scans_ = 0;
  have_offset_ = false;
  last_progress_ = now;
  if (cfg_.switch_to_scip2) expect("SCIP2.0", now);
  else expect("QT", now);
}

void ScipSession::consumed(std::size_t n) {
  n = std::min(n, out_len_);
  std::memmove(out_.data(), out_.data() + n, out_len_ - n);
  out_len_ -= n;
}

void ScipSession::fail(const char* reason) {
  if (state_ == State::kFailed) return;
  state_ = State::kFailed;
  note(reason);
}

TimeNs ScipSession::scan_period() const { return geometry_.scan_period() * (md_.interval + 1); }

bool ScipSession::check(TimeNs now) {
  if (state_ == State::kStarting && now - expect_since_ > from_seconds(cfg_.reply_timeout_s)) {
    ++counters_.timeouts;
    char msg[64];
    std::snprintf(msg, sizeof msg, "no reply to %s", expected_.data());
    fail(msg);
  } else if (state_ == State::kStreaming && now - last_progress_ > scan_period() * cfg_.stall_periods) {
    ++counters_.stalls;
    fail("stall: no scan for stall_periods scan periods");
  }
  return state_ != State::kFailed;
}

void ScipSession::receive(std::string_view bytes, TimeNs now, ScanSink& sink) {
  counters_.bytes_received += bytes.size();
  const std::uint64_t before = stream_.overflows();
  stream_.feed(bytes, [&](std::string_view reply) { on_reply(reply, now, sink); });
  if (stream_.overflows() != before) {
    counters_.overflows += stream_.overflows() - before;
    note("reply larger than the stream buffer");
  }
}

void ScipSession::on_reply(std::string_view bytes, TimeNs now, ScanSink& sink) {
  if (state_ == State::kFailed || state_ == State::kIdle) return;
  ScipReply r;
  const ScipError e = decode_reply(bytes, std::span<std::uint32_t>(values_), r);
  if (!e.ok()) {
    ++counters_.corrupt_replies;
    if (e.is_checksum()) ++counters_.checksum_errors;
    counters_.last_decode_error = e;
    e.describe(counters_.last_error.data(), counters_.last_error.size());
    return;
  }
  ++counters_.replies;

  if (state_ == State::kStreaming) {
    if (r.is_scan && r.scan.cmd[0] == 'M' && r.scan.cmd[1] == 'D') {
      if (r.has_data) {
        on_scan_reply(r, now, sink);
        return;
      }
      if (r.status_is('0', '0')) return;  // a repeated acknowledgement
    }
    if (!r.status_is('0', '0') && !r.status_is('9', '9')) {
      ++counters_.status_errors;
      char msg[96];
      std::snprintf(msg, sizeof msg, "status %c%c: %s", r.status[0], r.status[1],
                    scip_status_meaning(r.command, r.status[0], r.status[1]));
      fail(msg);
      return;
    }
    ++counters_.unexpected_replies;
    return;
  }

  // Start-up: only the reply to the command we are waiting for counts; stale
  // replies (data from before our QT) are ignored.
  const std::string_view want(expected_.data());
  const bool match = want == "SCIP2.0" ? r.echo == "SCIP2.0" : (r.command == want.substr(0, 2) && !r.has_data);
  if (!match) {
    ++counters_.unexpected_replies;
    return;
  }
  const bool ok = r.status_is('0', '0');
  if (want == "SCIP2.0") {  // "00" switched, "0E" already SCIP 2.0: both fine
    expect("QT", now);
  } else if (!ok) {
    ++counters_.status_errors;
    char msg[96];
    std::snprintf(msg, sizeof msg, "%s status %c%c: %s", want.data(), r.status[0], r.status[1],
                  scip_status_meaning(r.command, r.status[0], r.status[1]));
    fail(msg);
  } else if (want == "QT") {
    if (cfg_.query_version) expect("VV", now);
    else expect("PP", now);
  } else if (want == "VV") {
    std::string_view s;
    if (find_info(r.info, "VEND", s)) copy_text(info_.vendor, s);
    if (find_info(r.info, "PROD", s)) copy_text(info_.product, s);
    if (find_info(r.info, "FIRM", s)) copy_text(info_.firmware, s);
    if (find_info(r.info, "PROT", s)) copy_text(info_.protocol, s);
    if (find_info(r.info, "SERI", s)) copy_text(info_.serial, s);
    expect("PP", now);
  } else if (want == "PP") {
    if (!parse_geometry(r.info, geometry_)) {
      fail("PP: geometry (DMIN, DMAX, ARES, AMIN, AMAX, AFRT, SCAN) missing or invalid");
      return;
    }
    ScipScanCommand c;
    c.start = cfg_.start_step < 0 ? geometry_.amin : cfg_.start_step;
    c.end = cfg_.end_step < 0 ? geometry_.amax : cfg_.end_step;
    c.cluster = cfg_.cluster;
    c.interval = cfg_.scan_interval;
    c.scans = 0;
    if (c.start < geometry_.amin || c.end > geometry_.amax || c.start > c.end) {
      fail("configured steps outside the device's AMIN..AMAX");
      return;
    }
    if (c.beams() > cfg_.max_beams) {
      fail("scan has more beams than max_beams");
      return;
    }
    md_ = c;
    std::snprintf(md_line_, sizeof md_line_, "MD%04d%04d%02d%01d%02d", c.start, c.end, c.cluster, c.interval, c.scans);
    expect(md_line_, now);
  } else if (want.starts_with("MD")) {
    state_ = State::kStreaming;
    last_progress_ = now;
  }
}

void ScipSession::on_scan_reply(const ScipReply& r, TimeNs now, ScanSink& sink) {
  if (r.scan.start != md_.start || r.scan.end != md_.end || r.scan.cluster != md_.cluster) {
    ++counters_.unexpected_replies;
    return;
  }
  if (!to_laser_scan(geometry_, r.scan, std::span<const std::uint32_t>(values_.data(), r.value_count), scan_)) {
    ++counters_.unexpected_replies;
    return;
  }
  scan_.stamp = map_time(r.timestamp, now);
  scan_.seq = seq_++;
  ++counters_.scans;
  ++session_scans_;
  last_progress_ = now;
  sink.on_scan(scan_);
}

TimeNs ScipSession::map_time(std::uint32_t device_ms, TimeNs now) {
  if (!have_offset_) {
    have_offset_ = true;
    last_raw_ms_ = device_ms;
    unwrapped_ms_ = device_ms;
    offset_ = now - from_millis(unwrapped_ms_);
    return now;
  }
  if (device_ms < last_raw_ms_) ++counters_.timestamp_wraps;
  const std::uint32_t delta = (device_ms - last_raw_ms_) & (kScipTimestampModulus - 1u);
  last_raw_ms_ = device_ms;
  unwrapped_ms_ += delta;
  const TimeNs device = from_millis(unwrapped_ms_);
  const TimeNs candidate = now - device;
  const auto allowance = static_cast<TimeNs>(static_cast<double>(from_millis(delta)) * cfg_.clock_drift_ppm * 1e-6);
  offset_ = std::min(candidate, offset_ + allowance);
  return device + offset_;
}

}  // namespace carenav::hal::laser
