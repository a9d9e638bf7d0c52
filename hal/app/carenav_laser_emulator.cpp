// carenav-laser-emulator: a Hokuyo URG/UTM laser on 127.0.0.1:PORT speaking SCIP 2.0,
// fed by the simulator (map + pose) or by a recorded scan file. One client at a
// time; a new client gets a fresh device state (as after a power cycle of the
// link). Fault options make it misbehave on purpose for tests.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/hal/laser/recorded_scans.hpp"
#include "carenav/hal/laser/scip_device.hpp"
#include "carenav/hal/map/map_file.hpp"
#include "carenav/hal/sim/laser_model.hpp"

#include "app_util.hpp"

namespace {

using namespace carenav;
using namespace carenav::hal::laser;

using app::g_stop;
using app::monotonic;
using app::parse_double;

void usage() {
  std::fprintf(stderr,
               "usage: carenav-laser-emulator [--port N] (--map MAP.yaml --pose x,y,yaw | --scans FILE.csv[.gz])\n"
               "  --port N                 TCP port on 127.0.0.1 (default 10940; 0 picks a free one)\n"
               "  --map FILE --pose x,y,yaw  simulated UTM-30LX (1081 beams, 270 deg, 40 Hz) at a fixed pose (m, m, rad)\n"
               "  --noise-sigma M          simulated range noise (m, default 0.01)\n"
               "  --dropout P              simulated dropout probability per beam (default 0.002)\n"
               "  --seed N                 noise seed (default 1)\n"
               "  --scans FILE             recorded scans (/work/shared/data/laser format, plain or gzip), looped\n"
               "  --clock-start-ms N       device timestamp at start (to exercise the 24-bit wrap)\n"
               "  --corrupt-every N        every Nth scan reply gets a wrong checksum\n"
               "  --drop-connection-after N  close the connection after N scans (each connection)\n"
               "  --stall-after N          stop sending scans after N scans (each connection)\n"
               "Prints 'listening on port N' on stdout once ready.\n");
}

struct Options {
  int port = 10940;
  std::string map, scans;
  std::optional<Pose2> pose;
  double noise_sigma = 0.01, dropout = 0.002;
  std::uint64_t seed = 1;
  std::uint32_t clock_start_ms = 0;
  ScipFaults faults;
};

bool parse_int(const char* s, long lo, long hi, long& out) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) return false;
  out = v;
  return true;
}

std::optional<Options> parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") return std::nullopt;
    if (i + 1 >= argc) {
      std::fprintf(stderr, "carenav-laser-emulator: %s needs a value\n", a.c_str());
      return std::nullopt;
    }
    const char* v = argv[++i];
    long n = 0;
    bool ok = true;
    if (a == "--port") ok = parse_int(v, 0, 65535, n), o.port = static_cast<int>(n);
    else if (a == "--map") o.map = v;
    else if (a == "--scans") o.scans = v;
    else if (a == "--pose") {
      Pose2 p;
      ok = std::sscanf(v, "%lf,%lf,%lf", &p.x, &p.y, &p.yaw) == 3;
      o.pose = p;
    } else if (a == "--noise-sigma") ok = parse_double(v, o.noise_sigma) && o.noise_sigma >= 0.0;
    else if (a == "--dropout") ok = parse_double(v, o.dropout) && o.dropout >= 0.0 && o.dropout < 1.0;
    else if (a == "--seed") ok = parse_int(v, 0, 2147483647L, n), o.seed = static_cast<std::uint64_t>(n);
    else if (a == "--clock-start-ms") ok = parse_int(v, 0, (1L << 24) - 1, n), o.clock_start_ms = static_cast<std::uint32_t>(n);
    else if (a == "--corrupt-every") ok = parse_int(v, 0, 1000000, n), o.faults.corrupt_every = static_cast<int>(n);
    else if (a == "--drop-connection-after") ok = parse_int(v, 0, 1000000, n), o.faults.drop_after = static_cast<int>(n);
    else if (a == "--stall-after") ok = parse_int(v, 0, 1000000, n), o.faults.stall_after = static_cast<int>(n);
    else {
      std::fprintf(stderr, "carenav-laser-emulator: unknown option %s\n", a.c_str());
      return std::nullopt;
    }
    if (!ok) {
      std::fprintf(stderr, "carenav-laser-emulator: bad value for %s: %s\n", a.c_str(), v);
      return std::nullopt;
    }
  }
  if (o.map.empty() == o.scans.empty() || (!o.map.empty() && !o.pose)) {
    std::fprintf(stderr, "carenav-laser-emulator: give either --map and --pose, or --scans\n");
    return std::nullopt;
  }
  return o;
}

/// The scan source and the device profile it implies.
struct Source {
  ScipDeviceProfile profile;
  ScipDevice::ScanSource fn;
};

Source make_sim_source(const Options& o) {
  hal::sim::LaserModelConfig cfg;  // UTM-30LX-like: 1081 beams over 270°, 40 Hz
  cfg.noise_sigma = o.noise_sigma;
  cfg.dropout_probability = o.dropout;
  cfg.X_base_laser = Pose2{0.0, 0.0, 0.0};  // --pose is the laser's pose
  struct State {
    OccupancyGrid map;
    std::unique_ptr<hal::sim::LaserModel> model;
    Rng rng{1};
    hal::sim::ZigguratNormal normal;
    LaserScan scan;
    Pose2 pose;
  };
  auto st = std::make_shared<State>();
  st->map = hal::load_map_server(o.map);
  st->model = std::make_unique<hal::sim::LaserModel>(cfg, hal::sim::PersonBodyConfig{}, st->map);
  st->rng = Rng(o.seed);
  st->scan = st->model->make_scan_prototype();
  st->pose = *o.pose;
  Source s;
  s.profile.model = "UTM-30LX";
  s.profile.geometry.ares = 1440;
  s.profile.geometry.amin = 0;
  s.profile.geometry.amax = cfg.beams - 1;
  s.profile.geometry.afrt = (cfg.beams - 1) / 2;
  s.profile.geometry.dmin_mm = static_cast<int>(std::lround(cfg.range_min * 1000.0));
  s.profile.geometry.dmax_mm = static_cast<int>(std::lround(cfg.range_max * 1000.0));
  s.profile.geometry.scan_rpm = static_cast<int>(std::lround(cfg.rate_hz * 60.0));
  const ScipGeometry g = s.profile.geometry;
  s.fn = [st, g](TimeNs, std::span<std::uint32_t> mm) {
    st->model->scan(st->pose, {}, st->rng, st->normal, st->scan);
    for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = range_to_scip_mm(st->scan.ranges[i], g);
  };
  return s;
}

Source make_file_source(const Options& o) {
  auto rec = std::make_shared<RecordedScans>(load_recorded_scans(o.scans));
  Source s;
  s.profile.model = "URG-04LX";
  s.profile.geometry = rec->geometry();
  const ScipGeometry g = s.profile.geometry;
  auto next = std::make_shared<std::size_t>(0);
  s.fn = [rec, g, next](TimeNs, std::span<std::uint32_t> mm) {
    const auto r = rec->scan(*next);
    *next = (*next + 1) % rec->size();
    for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = range_to_scip_mm(r[i], g);
  };
  std::fprintf(stderr, "carenav-laser-emulator: %zu recorded scans of %zu beams, %d rpm\n", rec->size(), rec->beams,
               g.scan_rpm);
  return s;
}

int listen_on(int port, int& bound_port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 4) != 0) {
    ::close(fd);
    return -1;
  }
  socklen_t len = sizeof addr;
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  bound_port = ntohs(addr.sin_port);
  return fd;
}

/// Serves one connection until the client leaves, a fault drops it, or a signal.
void serve(int fd, ScipDevice& dev) {
  dev.reset();
  std::string in, out;
  char buf[4096];
  while (g_stop == 0) {
    TimeNs now = monotonic();
    while (dev.tick(now, out)) {
    }
    // Send what we have (blocking socket, bounded by the client's reading).
    std::size_t sent = 0;
    while (sent < out.size()) {
      const ssize_t n = ::send(fd, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) {
        if (n < 0 && errno == EINTR) continue;
        return;
      }
      sent += static_cast<std::size_t>(n);
    }
    out.clear();
    if (dev.drop_requested()) {
      std::fprintf(stderr, "carenav-laser-emulator: dropping the connection (fault)\n");
      return;
    }
    now = monotonic();
    const TimeNs due = dev.next_due();
    int timeout_ms = 100;
    if (due != std::numeric_limits<TimeNs>::max())
      timeout_ms = static_cast<int>(std::clamp<TimeNs>((due - now + kNsPerMillisecond - 1) / kNsPerMillisecond, 0, 100));
    pollfd p{fd, POLLIN, 0};
    const int rc = ::poll(&p, 1, timeout_ms);
    if (rc < 0 && errno != EINTR) return;
    if (rc > 0) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) return;  // client closed
      in.append(buf, static_cast<std::size_t>(n));
      if (in.size() > 65536) return;  // no command is that long: not a SCIP client
      std::size_t start = 0;
      for (std::size_t i = 0; i < in.size(); ++i) {
        if (in[i] == '\n' || in[i] == '\r') {
          dev.handle(std::string_view(in).substr(start, i - start), monotonic(), out);
          start = i + 1;
        }
      }
      in.erase(0, start);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const auto opts = parse(argc, argv);
  if (!opts) {
    usage();
    return 2;
  }
  std::signal(SIGINT, app::on_stop_signal);
  std::signal(SIGTERM, app::on_stop_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    Source src = opts->scans.empty() ? make_sim_source(*opts) : make_file_source(*opts);
    ScipDevice dev(src.profile, src.fn, opts->faults, monotonic(), opts->clock_start_ms);
    int port = 0;
    const int lfd = listen_on(opts->port, port);
    if (lfd < 0) {
      std::fprintf(stderr, "carenav-laser-emulator: cannot listen on 127.0.0.1:%d: %s\n", opts->port, std::strerror(errno));
      return 1;
    }
    std::printf("listening on port %d\n", port);
    std::fflush(stdout);
    while (g_stop == 0) {
      pollfd p{lfd, POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) continue;
      const int cfd = ::accept4(lfd, nullptr, nullptr, SOCK_CLOEXEC);
      if (cfd < 0) continue;
      const int one = 1;
      setsockopt(cfd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      serve(cfd, dev);
      ::close(cfd);
    }
    ::close(lfd);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "carenav-laser-emulator: %s\n", e.what());
    return 1;
  }
  return 0;
}
