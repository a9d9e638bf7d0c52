#include "carenav/rt/devices/laser_device.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include "device_util.hpp"

namespace carenav::rt {
namespace {

const LaserSourceConfig& checked(const LaserSourceConfig& cfg, const char* prefix) {
  Validator v(prefix);
  cfg.validate(v);
  v.check(cfg.is_scip(), "source", cfg.source, "must be \"scip\" for a LaserDevice");
  throw_if_invalid(v, "sensors");
  return cfg;
}

}  // namespace

LaserScan LaserDevice::make_prototype(const LaserSourceConfig& cfg) {
  LaserScan s;
  s.ranges.assign(static_cast<std::size_t>(std::max(cfg.expected_beams, 1)), 0.0f);
  return s;
}

LaserDevice::LaserDevice(const LaserSourceConfig& cfg, LaserScanQueue& scans, Doorbell& doorbell,
                         DeviceHealthMailbox& health, TimeNs time_origin, const char* key_prefix)
    : cfg_(checked(cfg, key_prefix)),
      origin_(time_origin),
      key_prefix_(key_prefix),
      client_(cfg_.scip),
      scans_(scans),
      doorbell_(doorbell),
      mailbox_(health),
      scratch_(make_prototype(cfg_)),
      queue_drops_at_start_(scans.drops()) {
  sink_.self = this;
}

TimeNs LaserDevice::period() const {
  // The device's own period once it has told us its geometry (PP) on some connection.
  if (client_.counters().scans > 0 || client_.streaming()) {
    const TimeNs p = client_.session().scan_period();
    if (p > 0) return p;
  }
  return from_seconds(cfg_.nominal_period_s);
}

void LaserDevice::Sink::on_scan(const LaserScan& scan) { self->on_scan(scan); }

void LaserDevice::on_scan(const LaserScan& scan) {
  if (refused_) return;
  const TimeNs t = now();
  if (scan.ranges.size() != static_cast<std::size_t>(cfg_.expected_beams)) {
    refuse(t, static_cast<int>(scan.ranges.size()));
    return;
  }
  scratch_ = scan;  // same size: no allocation
  scratch_.stamp = scan.stamp - origin_;
  scans_.push(scratch_);  // copy-assigns into a slot sized by make_prototype(): no allocation
  doorbell_.ring();
  health_.record_frame(t);
  scan_in_poll_ = true;
}

void LaserDevice::refuse(TimeNs now, int beams) {
  refused_ = true;
  const auto& md = client_.session().scan_command();
  char text[160];
  std::snprintf(text, sizeof text,
                "%s.expected_beams = %d but the device gives %d beams (steps %d..%d, cluster %d): refused, "
                "scan buffers are sized at start-up",
                key_prefix_, cfg_.expected_beams, beams, md.start, md.end, md.cluster);
  health_.record_error(now, text);
}

void LaserDevice::absorb_counters(TimeNs now) {
  const auto& c = client_.counters();
  // A corrupt or oversized reply is both an error and a lost scan.
  const std::uint64_t errors = c.corrupt_replies + c.status_errors + c.overflows;
  const std::uint64_t losses = c.corrupt_replies + c.overflows;
  if (errors > seen_errors_) {
    health_.errors += errors - seen_errors_;
    seen_errors_ = errors;
  }
  seen_losses_ = losses;
  health_.drops = seen_losses_ + (scans_.drops() - queue_drops_at_start_);
  // Connection problems (refused, timed out, stalled) are not frame errors but
  // are the most useful "last error" to report.
  if (!refused_ && std::memcmp(c.last_error.data(), seen_error_text_.data(), seen_error_text_.size()) != 0) {
    seen_error_text_ = c.last_error;
    detail::note_error(health_, now, std::string_view(c.last_error.data()));
  }
}

void LaserDevice::poll(TimeNs max_wait) {
  if (refused_) {
    detail::sleep_ns(max_wait);
    publish(now());
    return;
  }
  scan_in_poll_ = false;
  const TimeNs deadline = now() + max_wait;
  for (;;) {
    const TimeNs left = deadline - now();
    const int ms = static_cast<int>(std::clamp<TimeNs>((left + kNsPerMillisecond - 1) / kNsPerMillisecond, 0, 60'000));
    client_.poll(ms, sink_);
    // Check every new connection's beam count as soon as the scan command is agreed.
    if (!refused_ && client_.streaming() && client_.counters().connects != checked_connects_) {
      checked_connects_ = client_.counters().connects;
      const int beams = client_.session().scan_command().beams();
      if (beams != cfg_.expected_beams) refuse(now(), beams);
    }
    if (refused_) client_.close();
    if (scan_in_poll_ || refused_ || ms == 0 || now() >= deadline) break;
  }
  const TimeNs t = now();
  absorb_counters(t);
  publish(t);
}

void LaserDevice::publish(TimeNs now) {
  const TimeNs p = period();
  state_ = classify_device(health_, now, p, cfg_.stale_periods, refused_);
  detail::publish_health(mailbox_, second_, health_, state_, now, p, scans_.drops() - queue_drops_at_start_);
}

}  // namespace carenav::rt
