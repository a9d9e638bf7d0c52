// libFuzzer target: SCIP 2.0 bytes from the device side. The first byte picks
// the path: the decoder alone (with the LaserScan conversion and the info
// parsers), a session in start-up, a session already streaming (fed in chunks
// whose sizes come from the input), or the device model answering the bytes as
// command lines. Every path must reject bad input by counting, never crash.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "carenav/hal/laser/scip_codec.hpp"
#include "carenav/hal/laser/scip_device.hpp"
#include "carenav/hal/laser/scip_session.hpp"

namespace {

using namespace carenav;
using namespace carenav::hal::laser;

struct Sink : ScanSink {
  std::size_t n = 0;
  void on_scan(const LaserScan& s) override {
    n += s.ranges.size();
    if (s.ranges.size() > 4096) __builtin_trap();
  }
};

/// The device's start-up replies, computed once.
const std::string& startup_bytes() {
  static const std::string bytes = [] {
    std::string out;
    ScipDevice dev(ScipDeviceProfile{}, [](TimeNs, std::span<std::uint32_t> mm) {
      for (auto& v : mm) v = 1000;
    }, {}, 0);
    for (const char* c : {"SCIP2.0", "QT", "VV", "PP", "MD0000108001000"}) dev.handle(c, 0, out);
    return out;
  }();
  return bytes;
}

void decode_only(std::string_view in) {
  static std::vector<std::uint32_t> values(2048);
  static LaserScan scan = [] {
    LaserScan s;
    s.ranges.reserve(2048);
    return s;
  }();
  ScipReply r;
  const ScipError e = decode_reply(in, values, r);
  char text[96];
  e.describe(text, sizeof text);
  if (!e.ok()) return;
  if (r.has_data) {
    ScipGeometry g;
    to_laser_scan(g, r.scan, std::span<const std::uint32_t>(values.data(), r.value_count), scan);
  }
  ScipGeometry g;
  parse_geometry(r.info, g);
  std::string_view v;
  find_info(r.info, "VEND", v);
  scip_status_meaning(r.command, r.status[0], r.status[1]);
}

void session(std::string_view in, bool streaming) {
  ScipClientConfig cfg;
  cfg.buffer_bytes = 4096;  // small, so overflow handling is reached
  ScipSession s(cfg);
  Sink sink;
  s.start(0);
  if (streaming) s.receive(startup_bytes(), 0, sink);
  TimeNs t = 0;
  while (!in.empty()) {
    const std::size_t n = std::min<std::size_t>(in.size(), 1 + static_cast<unsigned char>(in[0]) % 97);
    s.receive(in.substr(0, n), t, sink);
    s.check(t);
    s.consumed(s.output().size());
    in.remove_prefix(n);
    t += 1'000'000;
  }
}

void device(std::string_view in) {
  ScipDevice dev(ScipDeviceProfile{}, [](TimeNs, std::span<std::uint32_t> mm) {
    for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = static_cast<std::uint32_t>(i * 37);
  }, {}, 0);
  std::string out;
  std::size_t start = 0;
  TimeNs t = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '\n') continue;
    dev.handle(in.substr(start, i - start), t, out);
    start = i + 1;
    t += 30'000'000;
    dev.tick(t, out);
    if (out.size() > (1u << 20)) out.clear();
  }
  // Whatever the device says must decode.
  std::vector<std::uint32_t> values(2048);
  ScipReply r;
  std::size_t pos = 0;
  while (pos < out.size()) {
    const std::size_t end = out.find("\n\n", pos);
    if (end == std::string::npos) break;
    if (!decode_reply(std::string_view(out).substr(pos, end + 2 - pos), values, r).ok()) __builtin_trap();
    pos = end + 2;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view in(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 4) {
    case 0: decode_only(in); break;
    case 1: session(in, false); break;
    case 2: session(in, true); break;
    default: device(in); break;
  }
  return 0;
}
