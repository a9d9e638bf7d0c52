// carenav-drive-emulator: CiA 402 wheel drives (one DriveEmulator per node) on a CAN
// bus — SocketCAN or the userspace virtual bus — for running the controller's CAN
// layer against something that behaves like the real drives. Faults can be
// scheduled on the command line or sent at run time over a Unix datagram socket.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "carenav/hal/can/can_transport.hpp"
#include "carenav/hal/can/can_transport_factory.hpp"
#include "carenav/hal/can/drive_emulator.hpp"

#include "app_util.hpp"

namespace {

using namespace carenav;
using namespace carenav::hal::can;

using app::g_stop;
using app::monotonic;
using app::parse_double;

void usage() {
  std::fprintf(stderr,
               "usage: carenav-drive-emulator --bus URI [options]\n"
               "  --bus URI               virtual:PATH (a running carenav-canbus) or socketcan:IF\n"
               "  --nodes LIST            node ids, comma separated (default 1,2)\n"
               "  --time-constant S       motor time constant (default 0.05 s)\n"
               "  --max-accel A           wheel acceleration limit (default 60 rad/s^2)\n"
               "  --max-velocity V        wheel velocity limit (default 25 rad/s)\n"
               "  --counts-per-rev N      encoder increments per motor revolution (default 4096)\n"
               "  --gear M:S              motor revolutions : wheel revolutions (default 16:1)\n"
               "  --velocity-unit U       counts/s per velocity unit (default 1)\n"
               "  --boot-time S           power-on / reset to boot-up message (default 0.05 s)\n"
               "  --heartbeat-ms N        power-on producer heartbeat time (default 0 = off)\n"
               "  --drop P                probability each emitted frame is lost (default 0)\n"
               "  --delay MS              every emitted frame is held this long (default 0)\n"
               "  --seed N                seed of the drop decisions (default 1)\n"
               "  --control PATH          Unix datagram socket for commands (one per datagram):\n"
               "                          overcurrent NODE | heartbeat-stop NODE | heartbeat-resume NODE |\n"
               "                          drop P | delay MS | status   (replies to the sender's address)\n"
               "  --fault SPEC@T          schedule a command T seconds after start, SPEC as above with ':'\n"
               "                          for the space, e.g. overcurrent:1@5.0, drop:0.1@2 (repeatable)\n"
               "  --duration S            exit after S seconds (default: run until SIGTERM/SIGINT)\n"
               "Prints 'drive emulator ready: nodes ... on URI' on stdout once the bus is open.\n");
}

struct ScheduledCommand {
  TimeNs at = 0;  ///< relative to start
  std::string command;
  bool done = false;
};

struct Options {
  std::string bus;
  std::vector<std::uint8_t> nodes{1, 2};
  DriveEmulatorConfig drive;
  std::string control;
  std::vector<ScheduledCommand> faults;
  double duration = 0.0;
};

bool parse_uint(const char* s, unsigned long lo, unsigned long hi, unsigned long& out) {
  char* end = nullptr;
  errno = 0;
  if (*s == '-') return false;
  const unsigned long v = std::strtoul(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) return false;
  out = v;
  return true;
}

bool parse_nodes(const std::string& s, std::vector<std::uint8_t>& out) {
  out.clear();
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    const std::string item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    unsigned long n = 0;
    if (!parse_uint(item.c_str(), 1, 127, n)) return false;
    if (std::find(out.begin(), out.end(), n) != out.end()) return false;
    out.push_back(static_cast<std::uint8_t>(n));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return !out.empty();
}

std::optional<Options> parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") return std::nullopt;
    if (i + 1 >= argc) {
      std::fprintf(stderr, "carenav-drive-emulator: %s needs a value\n", a.c_str());
      return std::nullopt;
    }
    const char* v = argv[++i];
    unsigned long n = 0;
    double d = 0.0;
    bool ok = true;
    if (a == "--bus") {
      o.bus = v;
    } else if (a == "--nodes") {
      ok = parse_nodes(v, o.nodes);
    } else if (a == "--time-constant") {
      ok = parse_double(v, o.drive.motor_time_constant);
    } else if (a == "--max-accel") {
      ok = parse_double(v, o.drive.max_acceleration);
    } else if (a == "--max-velocity") {
      ok = parse_double(v, o.drive.max_velocity);
    } else if (a == "--counts-per-rev") {
      ok = parse_uint(v, 1, 0xFFFFFFFFul, n);
      o.drive.counts_per_rev = static_cast<std::uint32_t>(n);
    } else if (a == "--gear") {
      unsigned m = 0, s = 0;
      char tail = 0;
      ok = std::sscanf(v, "%u:%u%c", &m, &s, &tail) == 2 && m >= 1 && s >= 1;
      o.drive.gear_motor_revs = m;
      o.drive.gear_shaft_revs = s;
    } else if (a == "--velocity-unit") {
      ok = parse_double(v, o.drive.velocity_unit);
    } else if (a == "--boot-time") {
      ok = parse_double(v, o.drive.boot_time);
    } else if (a == "--heartbeat-ms") {
      ok = parse_uint(v, 0, 65535, n);
      o.drive.default_heartbeat_ms = static_cast<std::uint16_t>(n);
    } else if (a == "--drop") {
      ok = parse_double(v, o.drive.drop_probability);
    } else if (a == "--delay") {
      ok = parse_double(v, d) && d >= 0.0;
      o.drive.delay = d * 1e-3;
    } else if (a == "--seed") {
      ok = parse_uint(v, 0, 0xFFFFFFFFul, n);
      o.drive.seed = n;
    } else if (a == "--control") {
      o.control = v;
    } else if (a == "--fault") {
      const std::string spec = v;
      const std::size_t at = spec.rfind('@');
      ok = at != std::string::npos && parse_double(spec.substr(at + 1).c_str(), d) && d >= 0.0;
      if (ok) {
        std::string cmd = spec.substr(0, at);
        std::replace(cmd.begin(), cmd.end(), ':', ' ');
        o.faults.push_back({from_seconds(d), cmd, false});
      }
    } else if (a == "--duration") {
      ok = parse_double(v, o.duration) && o.duration >= 0.0;
    } else {
      std::fprintf(stderr, "carenav-drive-emulator: unknown option %s\n", a.c_str());
      return std::nullopt;
    }
    if (!ok) {
      std::fprintf(stderr, "carenav-drive-emulator: bad value for %s: %s\n", a.c_str(), v);
      return std::nullopt;
    }
  }
  if (o.bus.empty()) {
    std::fprintf(stderr, "carenav-drive-emulator: --bus is required\n");
    return std::nullopt;
  }
  return o;
}

/// Runs one control command; the reply text goes into `reply`.
void run_command(const std::string& line, DriveEmulatorSet& drives, TimeNs now, FrameSink& sink, std::string& reply) {
  char verb[32] = {};
  char arg[64] = {};
  const int fields = std::sscanf(line.c_str(), "%31s %63s", verb, arg);
  const std::string v = fields >= 1 ? verb : "";
  auto node_arg = [&](DriveEmulator*& out) {
    unsigned long n = 0;
    out = fields == 2 && parse_uint(arg, 1, 127, n) ? drives.find(static_cast<std::uint8_t>(n)) : nullptr;
    if (out == nullptr) reply = "error: no such node: " + std::string(arg) + "\n";
    return out != nullptr;
  };
  DriveEmulator* d = nullptr;
  double x = 0.0;
  if (v == "overcurrent") {
    if (!node_arg(d)) return;
    d->inject_overcurrent(now, sink);
    reply = "ok overcurrent " + std::to_string(d->node_id()) + "\n";
  } else if (v == "heartbeat-stop" || v == "heartbeat-resume") {
    if (!node_arg(d)) return;
    d->set_heartbeat_enabled(v == "heartbeat-resume");
    reply = "ok " + v + " " + std::to_string(d->node_id()) + "\n";
  } else if (v == "drop") {
    if (fields != 2 || !parse_double(arg, x) || x < 0.0 || x > 1.0) {
      reply = "error: drop needs a probability in [0, 1]\n";
      return;
    }
    for (std::size_t i = 0; i < drives.size(); ++i) drives[i].set_drop_probability(x);
    reply = "ok drop " + std::string(arg) + "\n";
  } else if (v == "delay") {
    if (fields != 2 || !parse_double(arg, x) || x < 0.0 || x > 10000.0) {
      reply = "error: delay needs milliseconds in [0, 10000]\n";
      return;
    }
    for (std::size_t i = 0; i < drives.size(); ++i) drives[i].set_delay(from_seconds(x * 1e-3));
    reply = "ok delay " + std::string(arg) + "\n";
  } else if (v == "status") {
    reply.clear();
    for (std::size_t i = 0; i < drives.size(); ++i) {
      const DriveEmulator& e = drives[i];
      const DriveEmulatorStats& s = e.stats();
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "node %u nmt=%s state=\"%s\" statusword=0x%04X velocity=%.4f rad/s angle=%.4f rad "
                    "counts=%d controller_heartbeat=%s syncs=%llu rpdos=%llu tpdos=%llu sdo=%llu sdo_aborts=%llu "
                    "emcys=%llu malformed=%llu dropped=%llu\n",
                    unsigned{e.node_id()}, to_string(e.nmt_state()), to_string(e.drive_state()),
                    unsigned{e.statusword()}, e.wheel_velocity(), e.wheel_angle(), e.position_counts(),
                    e.controller_heartbeat_lost() ? "lost" : "ok", static_cast<unsigned long long>(s.syncs),
                    static_cast<unsigned long long>(s.rpdos), static_cast<unsigned long long>(s.tpdos),
                    static_cast<unsigned long long>(s.sdo_requests), static_cast<unsigned long long>(s.sdo_aborts),
                    static_cast<unsigned long long>(s.emcys), static_cast<unsigned long long>(s.malformed),
                    static_cast<unsigned long long>(s.dropped));
      reply += buf;
    }
  } else {
    reply = "error: unknown command: " + line + "\n";
  }
}

int open_control(const std::string& path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof addr.sun_path) {
    std::fprintf(stderr, "carenav-drive-emulator: control path too long: %s\n", path.c_str());
    return -1;
  }
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  ::unlink(path.c_str());
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    std::fprintf(stderr, "carenav-drive-emulator: cannot bind control socket %s: %s\n", path.c_str(),
                 std::strerror(errno));
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Options> parsed = parse(argc, argv);
  if (!parsed) {
    usage();
    return 2;
  }
  Options opt = *parsed;
  std::vector<DriveEmulatorConfig> configs;
  for (std::uint8_t n : opt.nodes) {
    DriveEmulatorConfig c = opt.drive;
    c.node_id = n;
    c.seed = opt.drive.seed * 131u + n;
    configs.push_back(c);
  }
  std::unique_ptr<DriveEmulatorSet> drives;
  try {
    drives = std::make_unique<DriveEmulatorSet>(configs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "carenav-drive-emulator: %s\n", e.what());
    return 2;
  }
  std::string error;
  std::unique_ptr<CanTransport> bus = open_can_transport(opt.bus, error);
  if (!bus) {
    std::fprintf(stderr, "carenav-drive-emulator: %s\n", error.c_str());
    return 1;
  }
  const can_filter all{0, 0};  // every standard and extended frame; the emulator sorts them
  bus->set_filters(std::span<const can_filter>(&all, 1));
  bus->set_error_mask(0);
  int control = -1;
  if (!opt.control.empty()) {
    control = open_control(opt.control);
    if (control < 0) return 1;
  }
  struct sigaction sa{};
  sa.sa_handler = app::on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  std::string nodes_text;
  for (std::uint8_t n : opt.nodes) nodes_text += (nodes_text.empty() ? "" : ",") + std::to_string(n);
  std::printf("drive emulator ready: nodes %s on %s\n", nodes_text.c_str(), bus->name().c_str());
  std::fflush(stdout);

  FrameSink sink(4096);
  const TimeNs period = kNsPerMillisecond;  // 1 kHz
  const TimeNs start = monotonic();
  TimeNs deadline = start;
  std::uint64_t overruns = 0, send_failures = 0;
  int exit_code = 0;
  std::string reply;
  char buf[512];
  while (g_stop == 0) {
    const TimeNs now = monotonic();
    if (opt.duration > 0.0 && now - start >= from_seconds(opt.duration)) break;
    RxFrame rx;
    for (int i = 0; i < 1024; ++i) {
      const IoStatus s = bus->receive(rx);
      if (s == IoStatus::kOk) {
        drives->on_frame(rx.frame, now, sink);
        continue;
      }
      if (s == IoStatus::kClosed) {
        std::fprintf(stderr, "carenav-drive-emulator: bus closed: %s\n", bus->last_error().c_str());
        g_stop = 1;
        exit_code = 1;
      }
      break;
    }
    for (auto& f : opt.faults) {
      if (f.done || now - start < f.at) continue;
      f.done = true;
      run_command(f.command, *drives, now, sink, reply);
      std::fprintf(stderr, "carenav-drive-emulator: scheduled %s: %s", f.command.c_str(), reply.c_str());
    }
    if (control >= 0) {
      for (int i = 0; i < 16; ++i) {
        sockaddr_un from{};
        socklen_t from_len = sizeof from;
        const ssize_t n = recvfrom(control, buf, sizeof buf - 1, 0, reinterpret_cast<sockaddr*>(&from), &from_len);
        if (n < 0) break;
        buf[n] = '\0';
        std::string line(buf, static_cast<std::size_t>(n));
        while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
        run_command(line, *drives, now, sink, reply);
        if (from_len > sizeof(sa_family_t))
          (void)sendto(control, reply.data(), reply.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from),
                       from_len);
      }
    }
    drives->step(now, sink);
    for (const can_frame& f : sink) {
      const IoStatus s = bus->send(f);
      if (s != IoStatus::kOk) ++send_failures;
      if (s == IoStatus::kClosed) {
        g_stop = 1;
        exit_code = 1;
      }
    }
    sink.clear();
    deadline += period;
    const TimeNs after = monotonic();
    if (after > deadline) {
      // Late: skip the missed slots, keep the phase.
      ++overruns;
      deadline += ((after - deadline) / period + 1) * period;
    }
    timespec ts{static_cast<time_t>(deadline / kNsPerSecond), static_cast<long>(deadline % kNsPerSecond)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && g_stop == 0) {
    }
  }
  if (control >= 0) {
    ::close(control);
    ::unlink(opt.control.c_str());
  }
  std::fprintf(stderr, "carenav-drive-emulator: stopped (overruns %llu, send failures %llu, sink overflows %llu)\n",
               static_cast<unsigned long long>(overruns), static_cast<unsigned long long>(send_failures),
               static_cast<unsigned long long>(sink.overflows()));
  return exit_code;
}
