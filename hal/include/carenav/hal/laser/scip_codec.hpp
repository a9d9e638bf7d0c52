#pragma once
// Hokuyo SCIP 2.0 encoding and decoding (URG-04LX / UTM-30LX style lasers).
//
// A reply is a sequence of LF-terminated lines ending with an empty line (LF LF):
//   echo of the command line            "MD0000108001000"      (no checksum)
//   status: 2 chars + checksum          "99b"
//   [timestamp: 4-char value + checksum] (scan replies only)
//   [data lines: up to 64 chars + checksum, values may straddle lines]
//   [info lines "KEY:VALUE;C" (VV, PP, II): checksum over the bytes before ';']
//   empty line
// Checksum of a line = (sum of its bytes & 0x3F) + 0x30. A value of k characters is
// sum (c_i − 0x30) << 6(k−1−i): 2 chars for MS/GS (< 4096), 3 for MD/GD (< 262144),
// 4 for the 24-bit millisecond timestamp.
//
// Decoding writes into caller-owned buffers and never allocates; the encoder side
// (emulator, tests) appends to std::string.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "carenav/core/samples.hpp"
#include "carenav/core/validation.hpp"

namespace carenav::hal::laser {

inline constexpr std::size_t kScipMaxDataChars = 64;  ///< data characters per line before the checksum
inline constexpr std::uint32_t kScipTimestampModulus = 1u << 24;  ///< the device's ms counter wraps here

/// (sum of bytes & 0x3F) + 0x30. Real-time safe.
char scip_checksum(std::string_view bytes);

/// Decodes 1..4 characters, each in 0x30..0x6F. False for a bad width or character. Real-time safe.
bool scip_decode_value(std::string_view chars, std::uint32_t& value);

/// Writes `width` (1..4) characters of `value`; false when it does not fit (value >= 64^width). Real-time safe.
bool scip_encode_value(std::uint32_t value, int width, char* out);

enum class ScipErrorKind : std::uint8_t {
  kNone,
  kEmpty,           ///< no echo line
  kUnterminated,    ///< a line without LF (truncated reply)
  kBadEcho,         ///< echo too short, or scan-command parameters not numeric
  kBadStatus,       ///< status line not 3 chars
  kChecksum,        ///< a line's checksum character does not match (`expected`, `got`)
  kBadTimestamp,    ///< timestamp line not 4 chars + checksum, or bad characters
  kBadDataLine,     ///< data line empty or longer than 64 chars + checksum
  kBadCharacter,    ///< a data character outside 0x30..0x6F
  kPartialValue,    ///< data ends in the middle of a value
  kTooManyValues,   ///< more values than the caller's buffer holds
  kCountMismatch,   ///< the number of values differs from what the echo asks for
  kBadInfoLine,     ///< an info line without "KEY:VALUE;C"
};

/// Why a reply was rejected: which line (1-based within the reply, echo = 1) and,
/// for checksums, the expected and received characters.
struct ScipError {
  ScipErrorKind kind = ScipErrorKind::kNone;
  int line = 0;
  char expected = 0;
  char got = 0;

  bool ok() const { return kind == ScipErrorKind::kNone; }
  bool is_checksum() const { return kind == ScipErrorKind::kChecksum; }
  /// Writes e.g. "line 4: checksum expected 'P' got 'Q'" (NUL-terminated, truncated to cap). Real-time safe.
  void describe(char* out, std::size_t cap) const;
  std::string to_string() const;  ///< not real-time safe
};
const char* scip_error_name(ScipErrorKind kind);

/// The parameters of MD/MS/GD/GS ("MD" start(4) end(4) cluster(2) [interval(1) scans(2)] [";tag"]).
struct ScipScanCommand {
  char cmd[2] = {'M', 'D'};
  int start = 0;      ///< first step
  int end = 0;        ///< last step (inclusive)
  int cluster = 1;    ///< steps merged into one value (0 is read as 1)
  int interval = 0;   ///< scans skipped between two sent (MD/MS)
  int scans = 0;      ///< MD/MS: number of scans (0 = unlimited); in a data echo, the remaining scans
  std::string_view tag;  ///< optional string after ';' (points into the parsed line)

  bool continuous() const { return cmd[0] == 'M'; }
  int width() const { return cmd[1] == 'S' ? 2 : 3; }  ///< characters per value
  int beams() const;  ///< values per scan: ceil((end − start + 1) / cluster), 0 when invalid
};

/// Parses an echo or command line (without LF). Real-time safe.
bool parse_scan_command(std::string_view line, ScipScanCommand& out);
/// "MD0000108001000[;tag]". Not real-time safe.
std::string format_scan_command(const ScipScanCommand& c);

/// What a status code means (SCIP 2.0 specification for the common codes, per
/// command for MD/MS/GD/GS parameter errors). Real-time safe (static strings).
const char* scip_status_meaning(std::string_view command, char s0, char s1);

/// One decoded reply; views point into the reply bytes.
struct ScipReply {
  std::string_view echo;      ///< first line
  std::string_view command;   ///< 2 letters, or the whole echo for "SCIP2.0"
  char status[2] = {0, 0};
  bool is_scan = false;       ///< MD/MS/GD/GS echo
  ScipScanCommand scan;       ///< valid when is_scan
  bool has_data = false;      ///< timestamp + values follow
  std::uint32_t timestamp = 0;  ///< ms, 24-bit device counter
  std::size_t value_count = 0;  ///< values written to the caller's buffer
  std::string_view info;      ///< the info lines (VV/PP/II), LF-separated, checksums verified

  bool status_is(char a, char b) const { return status[0] == a && status[1] == b; }
};

/// Decodes one complete reply (bytes through the terminating empty line; the
/// final LF may be missing). Scan data (status "99" for MD/MS, "00" for GD/GS) is
/// written to `values`; every line's checksum is checked. Real-time safe.
ScipError decode_reply(std::string_view bytes, std::span<std::uint32_t> values, ScipReply& out);

/// Value of "KEY:VALUE;C" in an info block (checksum already verified by decode_reply). Real-time safe.
bool find_info(std::string_view info, std::string_view key, std::string_view& value);
/// Same, parsed as a non-negative decimal integer.
bool find_info_int(std::string_view info, std::string_view key, int& value);

/// The device's geometry from PP (defaults: UTM-30LX).
struct ScipGeometry {
  int dmin_mm = 23;     ///< DMIN: shorter values are error codes
  int dmax_mm = 60000;  ///< DMAX
  int ares = 1440;      ///< ARES: steps per full turn
  int amin = 0;         ///< AMIN: first measurable step
  int amax = 1080;      ///< AMAX: last measurable step
  int afrt = 540;       ///< AFRT: step straight ahead (x axis)
  int scan_rpm = 2400;  ///< SCAN: motor speed, one scan per turn

  double step_angle(double step) const;  ///< rad, counter-clockwise from AFRT
  TimeNs scan_period() const;            ///< one turn
  void validate(Validator& v) const;
};
/// Reads DMIN, DMAX, ARES, AMIN, AMAX, AFRT, SCAN from a PP info block; false if any is missing.
bool parse_geometry(std::string_view info, ScipGeometry& out);

/// Fills `out` (angles, range limits, ranges) from decoded mm values. Beam k lies at
/// the centre of its cluster. Convention (URG/UTM): values below DMIN are error
/// codes (0 = no echo / too far, 1..19 = low intensity, interference, ...) → NaN;
/// values above DMAX → +inf; otherwise mm / 1000. Leaves stamp and seq alone.
/// False (out unchanged) when the value count does not match the command or
/// exceeds out.ranges' capacity. Real-time safe when the capacity suffices.
bool to_laser_scan(const ScipGeometry& g, const ScipScanCommand& c, std::span<const std::uint32_t> values_mm,
                   LaserScan& out);

// ---- encoder side (emulator, tests): appends to `out`; not real-time safe ----

/// echo LF status checksum LF LF.
void append_status_reply(std::string& out, std::string_view echo, std::string_view status);
/// echo, status, "KEY:VALUE;C" lines, empty line.
void append_info_reply(std::string& out, std::string_view echo, std::string_view status,
                       std::span<const std::pair<std::string_view, std::string>> items);
/// echo, status, timestamp, values of `width` chars in lines of 64 + checksum, empty line.
/// Values that do not fit the width are clipped to the largest code.
void append_scan_reply(std::string& out, std::string_view echo, std::string_view status, std::uint32_t timestamp,
                       std::span<const std::uint32_t> values, int width);

}  // namespace carenav::hal::laser
