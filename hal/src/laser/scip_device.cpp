#include "carenav/hal/laser/scip_device.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace carenav::hal::laser {
namespace {

bool digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

std::uint32_t range_to_scip_mm(float range_m, const ScipGeometry& g) {
  if (std::isnan(range_m)) return 1;
  const double mm = std::round(static_cast<double>(range_m) * 1000.0);
  if (!(mm <= g.dmax_mm)) return static_cast<std::uint32_t>(g.dmax_mm + 1);  // +inf too
  if (mm < 0.0) return 0;
  return static_cast<std::uint32_t>(mm);
}

ScipDevice::ScipDevice(ScipDeviceProfile profile, ScanSource source, ScipFaults faults, TimeNs boot,
                       std::uint32_t clock_start_ms)
    : profile_(std::move(profile)),
      source_(std::move(source)),
      faults_(faults),
      boot_(boot),
      clock_start_ms_(clock_start_ms) {
  Validator v;
  profile_.geometry.validate(v);
  throw_if_invalid(v, "laser emulator geometry");
  full_.resize(static_cast<std::size_t>(profile_.geometry.amax - profile_.geometry.amin + 1));
  out_values_.reserve(full_.size());
}

std::uint32_t ScipDevice::device_ms(TimeNs now) const {
  const auto ms = static_cast<std::uint64_t>((now - boot_) / kNsPerMillisecond) + clock_start_ms_;
  return static_cast<std::uint32_t>(ms % kScipTimestampModulus);
}

void ScipDevice::reset() {
  streaming_ = false;
  scans_this_connection_ = 0;
  drop_requested_ = false;
}

TimeNs ScipDevice::next_due() const { return streaming_ ? next_due_ : std::numeric_limits<TimeNs>::max(); }

void ScipDevice::handle(std::string_view line, TimeNs now, std::string& out) {
  const ScipGeometry& g = profile_.geometry;
  if (line.empty()) return;  // a bare LF: real devices ignore it
  if (line == "SCIP2.0") {
    append_status_reply(out, line, "00");
  } else if (line.starts_with("VV")) {
    const std::pair<std::string_view, std::string> items[] = {
        {"VEND", profile_.vendor}, {"PROD", profile_.product}, {"FIRM", profile_.firmware},
        {"PROT", "SCIP 2.0"},      {"SERI", profile_.serial}};
    append_info_reply(out, line, "00", items);
  } else if (line.starts_with("PP")) {
    const std::pair<std::string_view, std::string> items[] = {
        {"MODL", profile_.model},
        {"DMIN", std::to_string(g.dmin_mm)},
        {"DMAX", std::to_string(g.dmax_mm)},
        {"ARES", std::to_string(g.ares)},
        {"AMIN", std::to_string(g.amin)},
        {"AMAX", std::to_string(g.amax)},
        {"AFRT", std::to_string(g.afrt)},
        {"SCAN", std::to_string(g.scan_rpm)}};
    append_info_reply(out, line, "00", items);
  } else if (line.starts_with("II")) {
    const std::pair<std::string_view, std::string> items[] = {
        {"MODL", profile_.model},
        {"LASR", laser_on_ ? "ON" : "OFF"},
        {"SCSP", std::to_string(g.scan_rpm)},
        {"MESM", streaming_ ? "Measuring" : "Idle"},
        {"SBPS", "Ethernet 100 [Mbps]"},
        {"TIME", std::to_string(device_ms(now))},
        {"STAT", "Sensor works well."}};
    append_info_reply(out, line, "00", items);
  } else if (line.starts_with("BM")) {
    append_status_reply(out, line, laser_on_ ? "02" : "00");
    laser_on_ = true;
  } else if (line.starts_with("QT")) {
    streaming_ = false;
    laser_on_ = false;
    append_status_reply(out, line, "00");
  } else if (line.starts_with("RS")) {
    streaming_ = false;
    laser_on_ = false;
    append_status_reply(out, line, "00");
  } else if (line.size() >= 2 && (line[0] == 'M' || line[0] == 'G') && (line[1] == 'D' || line[1] == 'S')) {
    handle_scan_command(line, now, out);
  } else {
    append_status_reply(out, line, "0E");
  }
}

void ScipDevice::handle_scan_command(std::string_view line, TimeNs now, std::string& out) {
  const ScipGeometry& g = profile_.geometry;
  const bool continuous = line[0] == 'M';
  std::string_view p = line.substr(2);
  if (const std::size_t semi = p.find(';'); semi != std::string_view::npos) {
    if (p.size() - semi - 1 > 16) return append_status_reply(out, line, "0G");
    p = p.substr(0, semi);
  }
  if (p.size() != (continuous ? 13u : 10u)) return append_status_reply(out, line, "0C");
  if (!digits(p.substr(0, 4))) return append_status_reply(out, line, "01");
  if (!digits(p.substr(4, 4))) return append_status_reply(out, line, "02");
  if (!digits(p.substr(8, 2))) return append_status_reply(out, line, "03");
  if (continuous && !digits(p.substr(10, 1))) return append_status_reply(out, line, "06");
  if (continuous && !digits(p.substr(11, 2))) return append_status_reply(out, line, "07");
  ScipScanCommand c;
  if (!parse_scan_command(line, c)) return append_status_reply(out, line, "0C");
  if (c.end > g.amax || c.start < g.amin) return append_status_reply(out, line, "04");
  if (c.end < c.start) return append_status_reply(out, line, "05");
  if (!continuous) {
    append_scan(c, "00", now, out);
    return;
  }
  laser_on_ = true;
  append_status_reply(out, line, "00");
  md_ = c;
  md_line_.assign(line);
  md_.tag = {};
  remaining_ = c.scans;
  streaming_ = true;
  next_due_ = now;
}

void ScipDevice::append_scan(const ScipScanCommand& c, std::string_view status, TimeNs now, std::string& out) {
  const ScipGeometry& g = profile_.geometry;
  source_(now, std::span<std::uint32_t>(full_));
  out_values_.clear();
  const int cluster = std::max(c.cluster, 1);
  for (int s = c.start; s <= c.end; s += cluster) {
    std::uint32_t v = std::numeric_limits<std::uint32_t>::max();
    for (int k = s; k < std::min(s + cluster, c.end + 1); ++k) v = std::min(v, full_[static_cast<std::size_t>(k - g.amin)]);
    out_values_.push_back(v);
  }
  std::string echo;
  if (c.continuous()) {
    echo = md_line_;
    char rem[3];
    std::snprintf(rem, sizeof rem, "%02d", c.scans == 0 ? 0 : remaining_);
    echo[13] = rem[0];
    echo[14] = rem[1];
  } else {
    echo = format_scan_command(c);
  }
  append_scan_reply(out, echo, status, device_ms(now), out_values_, c.width());
}

bool ScipDevice::tick(TimeNs now, std::string& out) {
  if (!streaming_ || now < next_due_) return false;
  if (faults_.stall_after > 0 && scans_this_connection_ >= static_cast<std::uint64_t>(faults_.stall_after)) return false;
  const TimeNs period = profile_.geometry.scan_period() * (md_.interval + 1);
  // Keep the schedule; after a long gap resynchronise instead of bursting.
  next_due_ = (now - next_due_ > period) ? now + period : next_due_ + period;
  if (md_.scans > 0) --remaining_;
  append_scan(md_, "99", now, out);
  ++scans_this_connection_;
  ++scans_sent_total_;
  if (faults_.corrupt_every > 0 && scans_sent_total_ % static_cast<std::uint64_t>(faults_.corrupt_every) == 0) {
    // The reply ends "<checksum> LF LF": change the last data line's checksum.
    char& cs = out[out.size() - 3];
    cs = cs == '0' ? '1' : '0';
  }
  if (md_.scans > 0 && remaining_ <= 0) streaming_ = false;
  if (faults_.drop_after > 0 && scans_this_connection_ >= static_cast<std::uint64_t>(faults_.drop_after))
    drop_requested_ = true;
  return true;
}

}  // namespace carenav::hal::laser
