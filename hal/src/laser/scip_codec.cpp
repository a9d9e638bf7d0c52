#include "carenav/hal/laser/scip_codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace carenav::hal::laser {
namespace {

constexpr char kLf = '\n';

bool scip_char(char c) { return c >= 0x30 && c <= 0x6F; }

/// Reads a line starting at pos (without its LF); false when no LF follows.
bool next_line(std::string_view bytes, std::size_t& pos, std::string_view& line) {
  if (pos >= bytes.size()) return false;
  const std::size_t lf = bytes.find(kLf, pos);
  if (lf == std::string_view::npos) return false;
  line = bytes.substr(pos, lf - pos);
  pos = lf + 1;
  return true;
}

bool parse_digits(std::string_view s, int& out) {
  if (s.empty()) return false;
  int v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  out = v;
  return true;
}

ScipError error(ScipErrorKind kind, int line, char expected = 0, char got = 0) {
  return ScipError{kind, line, expected, got};
}

void put_digits(std::string& out, int value, int width) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%0*d", width, value);
  out.append(buf, static_cast<std::size_t>(width));
}

void append_line_with_checksum(std::string& out, std::string_view body) {
  out.append(body);
  out.push_back(scip_checksum(body));
  out.push_back(kLf);
}

}  // namespace

char scip_checksum(std::string_view bytes) {
  unsigned sum = 0;
  for (char c : bytes) sum += static_cast<unsigned char>(c);
  return static_cast<char>((sum & 0x3Fu) + 0x30u);
}

bool scip_decode_value(std::string_view chars, std::uint32_t& value) {
  if (chars.empty() || chars.size() > 4) return false;
  std::uint32_t v = 0;
  for (char c : chars) {
    if (!scip_char(c)) return false;
    v = (v << 6) | static_cast<std::uint32_t>(c - 0x30);
  }
  value = v;
  return true;
}

bool scip_encode_value(std::uint32_t value, int width, char* out) {
  if (width < 1 || width > 4) return false;
  if (value >= (1u << (6 * width))) return false;
  for (int i = width - 1; i >= 0; --i) {
    out[i] = static_cast<char>((value & 0x3Fu) + 0x30u);
    value >>= 6;
  }
  return true;
}

const char* scip_error_name(ScipErrorKind kind) {
  switch (kind) {
    case ScipErrorKind::kNone: return "ok";
    case ScipErrorKind::kEmpty: return "empty reply";
    case ScipErrorKind::kUnterminated: return "unterminated (truncated) reply";
    case ScipErrorKind::kBadEcho: return "bad command echo";
    case ScipErrorKind::kBadStatus: return "bad status line";
    case ScipErrorKind::kChecksum: return "checksum";
    case ScipErrorKind::kBadTimestamp: return "bad timestamp line";
    case ScipErrorKind::kBadDataLine: return "bad data line length";
    case ScipErrorKind::kBadCharacter: return "character outside 0x30..0x6F";
    case ScipErrorKind::kPartialValue: return "data ends inside a value";
    case ScipErrorKind::kTooManyValues: return "more values than the buffer holds";
    case ScipErrorKind::kCountMismatch: return "value count differs from the echo";
    case ScipErrorKind::kBadInfoLine: return "bad info line";
  }
  return "?";
}

void ScipError::describe(char* out, std::size_t cap) const {
  if (cap == 0) return;
  if (kind == ScipErrorKind::kChecksum) {
    std::snprintf(out, cap, "line %d: checksum expected '%c' got '%c'", line, expected, got);
  } else {
    std::snprintf(out, cap, "line %d: %s", line, scip_error_name(kind));
  }
}

std::string ScipError::to_string() const {
  char buf[96];
  describe(buf, sizeof buf);
  return buf;
}

int ScipScanCommand::beams() const {
  const int c = std::max(cluster, 1);
  if (end < start) return 0;
  return (end - start + 1 + c - 1) / c;
}

bool parse_scan_command(std::string_view line, ScipScanCommand& out) {
  if (line.size() < 12) return false;
  const char c0 = line[0], c1 = line[1];
  if (!((c0 == 'M' || c0 == 'G') && (c1 == 'D' || c1 == 'S'))) return false;
  std::string_view params = line.substr(2);
  std::string_view tag;
  if (const std::size_t semi = params.find(';'); semi != std::string_view::npos) {
    tag = params.substr(semi + 1);
    params = params.substr(0, semi);
    if (tag.size() > 16) return false;
  }
  ScipScanCommand c;
  c.cmd[0] = c0;
  c.cmd[1] = c1;
  c.tag = tag;
  const std::size_t expected = c0 == 'M' ? 13 : 10;
  if (params.size() != expected) return false;
  if (!parse_digits(params.substr(0, 4), c.start) || !parse_digits(params.substr(4, 4), c.end) ||
      !parse_digits(params.substr(8, 2), c.cluster))
    return false;
  if (c0 == 'M' && (!parse_digits(params.substr(10, 1), c.interval) || !parse_digits(params.substr(11, 2), c.scans)))
    return false;
  if (c.cluster == 0) c.cluster = 1;
  out = c;
  return true;
}

std::string format_scan_command(const ScipScanCommand& c) {
  std::string s(c.cmd, 2);
  put_digits(s, c.start, 4);
  put_digits(s, c.end, 4);
  put_digits(s, c.cluster, 2);
  if (c.continuous()) {
    put_digits(s, c.interval, 1);
    put_digits(s, c.scans, 2);
  }
  if (!c.tag.empty()) {
    s.push_back(';');
    s.append(c.tag);
  }
  return s;
}

const char* scip_status_meaning(std::string_view command, char s0, char s1) {
  const bool scan = command.size() >= 2 && (command[0] == 'M' || command[0] == 'G') &&
                    (command[1] == 'D' || command[1] == 'S');
  if (s0 == '0') {
    switch (s1) {
      case '0': return "command received without error";
      case 'A': return "unable to create transmission data or reply internally";
      case 'B': return "buffer shortage, or command repeated that is already processed";
      case 'C': return "command with insufficient parameters";
      case 'D': return "undefined command";
      case 'E': return "undefined command";
      case 'F': return "command with insufficient parameters";
      case 'G': return "string after ';' exceeds 16 characters";
      case 'H': return "string after ';' has invalid characters";
      case 'I': return "sensor is in firmware update mode";
      default: break;
    }
    if (scan) {
      switch (s1) {
        case '1': return "starting step has a non-numeric value";
        case '2': return "end step has a non-numeric value";
        case '3': return "cluster count has a non-numeric value";
        case '4': return "end step is out of range";
        case '5': return "end step is smaller than the starting step";
        case '6': return "scan interval has a non-numeric value";
        case '7': return "number of scans has a non-numeric value";
        default: break;
      }
    }
  }
  if (s0 >= '0' && s0 <= '9' && s1 >= '0' && s1 <= '9') {
    const int code = (s0 - '0') * 10 + (s1 - '0');
    if (code == 99) return "scan data follows";
    if (code == 98) return "resumed after confirming normal operation";
    if (code >= 21 && code <= 49) return "processing stopped to verify an error (hardware trouble)";
    if (code >= 50 && code <= 97) return "hardware trouble (laser, motor, ...)";
  }
  return "unknown status";
}

ScipError decode_reply(std::string_view bytes, std::span<std::uint32_t> values, ScipReply& out) {
  out = ScipReply{};
  std::size_t pos = 0;
  std::string_view line;
  int line_no = 1;
  if (!next_line(bytes, pos, line)) return error(bytes.empty() ? ScipErrorKind::kEmpty : ScipErrorKind::kUnterminated, 1);
  if (line.empty()) return error(ScipErrorKind::kEmpty, 1);
  // Devices echo whatever line they got, however short.
  out.echo = line;
  out.command = line.starts_with("SCIP") ? line : line.substr(0, 2);
  const bool scan_cmd =
      line.size() >= 2 && (line[0] == 'M' || line[0] == 'G') && (line[1] == 'D' || line[1] == 'S');
  // A device echoes a malformed scan command too, with an error status: only a
  // success or data reply needs a well-formed echo.
  const bool bad_scan_echo = scan_cmd && !parse_scan_command(line, out.scan);
  out.is_scan = scan_cmd && !bad_scan_echo;

  line_no = 2;
  if (!next_line(bytes, pos, line)) return error(ScipErrorKind::kUnterminated, line_no);
  if (line.size() != 3) return error(ScipErrorKind::kBadStatus, line_no);
  if (const char sum = scip_checksum(line.substr(0, 2)); sum != line[2])
    return error(ScipErrorKind::kChecksum, line_no, sum, line[2]);
  out.status[0] = line[0];
  out.status[1] = line[1];
  if (bad_scan_echo && (out.status_is('0', '0') || out.status_is('9', '9'))) return error(ScipErrorKind::kBadEcho, 1);

  out.has_data = out.is_scan && (out.scan.continuous() ? out.status_is('9', '9') : out.status_is('0', '0'));
  if (out.has_data) {
    ++line_no;
    if (!next_line(bytes, pos, line)) return error(ScipErrorKind::kUnterminated, line_no);
    if (line.size() != 5) return error(ScipErrorKind::kBadTimestamp, line_no);
    if (const char sum = scip_checksum(line.substr(0, 4)); sum != line[4])
      return error(ScipErrorKind::kChecksum, line_no, sum, line[4]);
    if (!scip_decode_value(line.substr(0, 4), out.timestamp)) return error(ScipErrorKind::kBadTimestamp, line_no);

    const int width = out.scan.width();
    std::uint32_t acc = 0;
    int have = 0;
    std::size_t n = 0;
    for (;;) {
      ++line_no;
      if (!next_line(bytes, pos, line)) return error(ScipErrorKind::kUnterminated, line_no);
      if (line.empty()) break;
      if (line.size() < 2 || line.size() > kScipMaxDataChars + 1) return error(ScipErrorKind::kBadDataLine, line_no);
      const std::string_view data = line.substr(0, line.size() - 1);
      if (const char sum = scip_checksum(data); sum != line.back())
        return error(ScipErrorKind::kChecksum, line_no, sum, line.back());
      for (char c : data) {
        if (!scip_char(c)) return error(ScipErrorKind::kBadCharacter, line_no);
        acc = (acc << 6) | static_cast<std::uint32_t>(c - 0x30);
        if (++have == width) {
          if (n >= values.size()) return error(ScipErrorKind::kTooManyValues, line_no);
          values[n++] = acc;
          acc = 0;
          have = 0;
        }
      }
    }
    if (have != 0) return error(ScipErrorKind::kPartialValue, line_no);
    if (n != static_cast<std::size_t>(out.scan.beams())) return error(ScipErrorKind::kCountMismatch, line_no);
    out.value_count = n;
    return {};
  }

  const std::size_t info_begin = pos;
  std::size_t info_end = pos;
  for (;;) {
    ++line_no;
    if (!next_line(bytes, pos, line)) return error(ScipErrorKind::kUnterminated, line_no);
    if (line.empty()) break;
    if (line.size() < 3 || line[line.size() - 2] != ';' || line.find(':') == std::string_view::npos)
      return error(ScipErrorKind::kBadInfoLine, line_no);
    // The info-line checksum covers the bytes before ';' (e.g. "AMIN:44;7").
    if (const char sum = scip_checksum(line.substr(0, line.size() - 2)); sum != line.back())
      return error(ScipErrorKind::kChecksum, line_no, sum, line.back());
    info_end = pos;
  }
  out.info = bytes.substr(info_begin, info_end - info_begin);
  return {};
}

bool find_info(std::string_view info, std::string_view key, std::string_view& value) {
  std::size_t pos = 0;
  std::string_view line;
  while (next_line(info, pos, line)) {
    if (line.size() > key.size() + 2 && line.starts_with(key) && line[key.size()] == ':') {
      value = line.substr(key.size() + 1, line.size() - key.size() - 3);
      return true;
    }
  }
  return false;
}

bool find_info_int(std::string_view info, std::string_view key, int& value) {
  std::string_view s;
  if (!find_info(info, key, s) || s.size() > 9) return false;
  return parse_digits(s, value);
}

double ScipGeometry::step_angle(double step) const {
  return (step - static_cast<double>(afrt)) * 2.0 * std::numbers::pi / static_cast<double>(ares);
}

TimeNs ScipGeometry::scan_period() const { return hz_to_period(static_cast<double>(scan_rpm) / 60.0); }

void ScipGeometry::validate(Validator& v) const {
  v.check(dmin_mm >= 0, "dmin_mm", dmin_mm, "must be >= 0");
  v.check(dmax_mm > dmin_mm, "dmax_mm", dmax_mm, "must exceed dmin_mm");
  v.check(ares > 0 && ares <= 100000, "ares", ares, "must be in (0, 100000]");
  v.check(amin >= 0 && amin <= amax, "amin", amin, "must be in [0, amax]");
  v.check(amax < 10000, "amax", amax, "must be < 10000 (4-digit steps)");
  v.check(afrt >= amin && afrt <= amax, "afrt", afrt, "must be in [amin, amax]");
  v.check(scan_rpm > 0 && scan_rpm <= 60000, "scan_rpm", scan_rpm, "must be in (0, 60000]");
}

bool parse_geometry(std::string_view info, ScipGeometry& out) {
  ScipGeometry g;
  if (!find_info_int(info, "DMIN", g.dmin_mm) || !find_info_int(info, "DMAX", g.dmax_mm) ||
      !find_info_int(info, "ARES", g.ares) || !find_info_int(info, "AMIN", g.amin) ||
      !find_info_int(info, "AMAX", g.amax) || !find_info_int(info, "AFRT", g.afrt) ||
      !find_info_int(info, "SCAN", g.scan_rpm))
    return false;
  Validator v;
  g.validate(v);
  if (!v.ok()) return false;
  out = g;
  return true;
}

bool to_laser_scan(const ScipGeometry& g, const ScipScanCommand& c, std::span<const std::uint32_t> values_mm,
                   LaserScan& out) {
  const int beams = c.beams();
  if (beams <= 0 || values_mm.size() != static_cast<std::size_t>(beams) || values_mm.size() > out.ranges.capacity())
    return false;
  const int cluster = std::max(c.cluster, 1);
  const double increment = 2.0 * std::numbers::pi * cluster / static_cast<double>(g.ares);
  out.angle_min = static_cast<float>(g.step_angle(c.start + 0.5 * (cluster - 1)));
  out.angle_increment = static_cast<float>(increment);
  out.range_min = static_cast<float>(g.dmin_mm) * 0.001f;
  out.range_max = static_cast<float>(g.dmax_mm) * 0.001f;
  out.ranges.resize(values_mm.size());  // within capacity: no allocation
  const auto dmin = static_cast<std::uint32_t>(g.dmin_mm), dmax = static_cast<std::uint32_t>(g.dmax_mm);
  for (std::size_t i = 0; i < values_mm.size(); ++i) {
    const std::uint32_t v = values_mm[i];
    if (v < dmin) out.ranges[i] = std::numeric_limits<float>::quiet_NaN();
    else if (v > dmax) out.ranges[i] = std::numeric_limits<float>::infinity();
    else out.ranges[i] = static_cast<float>(v) * 0.001f;
  }
  return true;
}

void append_status_reply(std::string& out, std::string_view echo, std::string_view status) {
  out.append(echo);
  out.push_back(kLf);
  append_line_with_checksum(out, status);
  out.push_back(kLf);
}

void append_info_reply(std::string& out, std::string_view echo, std::string_view status,
                       std::span<const std::pair<std::string_view, std::string>> items) {
  out.append(echo);
  out.push_back(kLf);
  append_line_with_checksum(out, status);
  std::string body;
  for (const auto& [key, value] : items) {
    body.assign(key);
    body.push_back(':');
    body.append(value);
    out.append(body);
    out.push_back(';');
    out.push_back(scip_checksum(body));
    out.push_back(kLf);
  }
  out.push_back(kLf);
}

void append_scan_reply(std::string& out, std::string_view echo, std::string_view status, std::uint32_t timestamp,
                       std::span<const std::uint32_t> values, int width) {
  out.append(echo);
  out.push_back(kLf);
  append_line_with_checksum(out, status);
  char ts[4];
  scip_encode_value(timestamp % kScipTimestampModulus, 4, ts);
  append_line_with_checksum(out, std::string_view(ts, 4));
  const std::uint32_t largest = (1u << (6 * width)) - 1u;
  char line[kScipMaxDataChars];
  std::size_t used = 0;
  for (std::uint32_t v : values) {
    char enc[4];
    scip_encode_value(std::min(v, largest), width, enc);
    for (int k = 0; k < width; ++k) {
      line[used++] = enc[k];
      if (used == kScipMaxDataChars) {
        append_line_with_checksum(out, std::string_view(line, used));
        used = 0;
      }
    }
  }
  if (used > 0) append_line_with_checksum(out, std::string_view(line, used));
  out.push_back(kLf);
}

}  // namespace carenav::hal::laser
