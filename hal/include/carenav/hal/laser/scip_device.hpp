#pragma once
// The device side of SCIP 2.0, free of I/O: answers command lines and produces
// the scan replies that are due, as a URG/UTM laser would. Used by
// carenav-laser-emulator and by tests. Not real-time code (appends to std::string).
//
// Commands: VV, PP, II, BM, QT, RS, SCIP2.0, MD/MS (continuous, with the scan
// count and the scan interval; the echo of each data reply carries the remaining
// scans), GD/GS (one scan). Unknown commands get status "0E".
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "carenav/core/time.hpp"
#include "carenav/hal/laser/scip_codec.hpp"

namespace carenav::hal::laser {

struct ScipDeviceProfile {
  ScipGeometry geometry;
  std::string vendor = "Hokuyo Automatic Co., Ltd.";
  std::string product = "carenav-laser-emulator";
  std::string firmware = "1.0.0";
  std::string serial = "EMU00001";
  std::string model = "UTM-30LX";
};

/// Test faults, counted per connection (they repeat after each reset()).
struct ScipFaults {
  int corrupt_every = 0;  ///< every Nth scan reply gets a wrong checksum (0: never)
  int drop_after = 0;     ///< request a disconnect after N scans (0: never)
  int stall_after = 0;    ///< stop sending scans after N scans, connection kept (0: never)
};

/// Converts a range in m to the value the device sends: finite ranges in mm; NaN
/// → error code 1 (weak echo); +inf or beyond DMAX → DMAX + 1 (decoded as "no
/// return", +inf). MS/GS (2 characters) cannot carry more than 4095.
std::uint32_t range_to_scip_mm(float range_m, const ScipGeometry& g);

class ScipDevice {
 public:
  /// Fills `mm` (AMAX − AMIN + 1 values, step AMIN first) with the scan taken at `now`.
  using ScanSource = std::function<void(TimeNs now, std::span<std::uint32_t> mm)>;

  /// Device time starts at clock_start_ms when `boot` is passed. Not real-time safe.
  ScipDevice(ScipDeviceProfile profile, ScanSource source, ScipFaults faults, TimeNs boot,
             std::uint32_t clock_start_ms = 0);

  /// New connection: streaming stops, fault counters restart.
  void reset();
  /// Handles one command line (without its LF or CR); appends the reply to `out`.
  void handle(std::string_view line, TimeNs now, std::string& out);
  /// Appends the next scan reply if one is due at `now`; true if it did.
  bool tick(TimeNs now, std::string& out);
  /// When the next scan is due (INT64_MAX when not streaming).
  TimeNs next_due() const;
  /// True once drop_after scans were sent on this connection.
  bool drop_requested() const { return drop_requested_; }
  std::uint64_t scans_sent() const { return scans_sent_total_; }
  std::uint32_t device_ms(TimeNs now) const;
  const ScipDeviceProfile& profile() const { return profile_; }

 private:
  void handle_scan_command(std::string_view line, TimeNs now, std::string& out);
  void append_scan(const ScipScanCommand& c, std::string_view status, TimeNs now, std::string& out);

  ScipDeviceProfile profile_;
  ScanSource source_;
  ScipFaults faults_;
  TimeNs boot_;
  std::uint32_t clock_start_ms_;
  std::vector<std::uint32_t> full_;  ///< AMIN..AMAX
  std::vector<std::uint32_t> out_values_;
  bool laser_on_ = false;
  bool streaming_ = false;
  ScipScanCommand md_;
  std::string md_line_;  ///< the command as received (its tag included)
  int remaining_ = 0;    ///< scans left when md_.scans > 0
  TimeNs next_due_ = 0;
  std::uint64_t scans_this_connection_ = 0;
  std::uint64_t scans_sent_total_ = 0;
  bool drop_requested_ = false;
};

}  // namespace carenav::hal::laser
