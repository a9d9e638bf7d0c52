// carenav-can-latency: timing of the production CAN path on real threads and
// CLOCK_MONOTONIC, as the controller's drive thread runs it:
//
//   CAN thread   PeriodicLoop at 100 Hz → CanBusStage → Cia402Client (SYNC, RPDOs, heartbeat)
//   drives       DriveEmulatorSet for nodes 1 and 2, stepped at 1 kHz on its own thread
//   bus          a threaded VirtualBusHub on a temporary Unix socket
//   monitor      a third node that receives every frame and stamps it on receipt
//
// It measures
//  1. SYNC period jitter: intervals between consecutive SYNC frames (0x080) as
//     the monitor sees them, next to the CAN thread's own wake-up latency;
//  2. command → RPDO round trip: at seeded random moments a new wheel target is
//     published to wiring.wheel_command; the time until the monitor sees the
//     first RPDO1 (0x201) carrying it.
//
//   carenav-can-latency --seconds 60 [--priority 80] [--cpu 1] [--seed 1] [--json out.json]
//
// Every sample is kept (buffers sized before the threads start) and the
// percentiles are exact (nearest rank).
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "carenav/estimation/world_snapshot.hpp"
#include "carenav/hal/can/canopen_codec.hpp"
#include "carenav/hal/can/cia402_client.hpp"
#include "carenav/hal/can/drive_emulator.hpp"
#include "carenav/hal/can/virtual_bus_hub.hpp"
#include "carenav/hal/can/virtual_bus_transport.hpp"
#include "carenav/rt/clock.hpp"
#include "carenav/rt/periodic_loop.hpp"
#include "carenav/rt/stages/can_bus_stage.hpp"
#include "carenav/rt/thread_settings.hpp"
#include "carenav/rt/wiring.hpp"

namespace {

using namespace carenav;
using namespace carenav::rt;
namespace can = carenav::hal::can;

constexpr TimeNs kCanPeriod = 10 * kNsPerMillisecond;  // 100 Hz, the controller's drive rate
constexpr TimeNs kDrivePeriod = kNsPerMillisecond;     // 1 kHz emulated drive firmware
constexpr TimeNs kBringUpTimeout = 10 * kNsPerSecond;
constexpr TimeNs kRoundTripTimeout = 500 * kNsPerMillisecond;  // a command not seen by then is counted lost

struct Options {
  double seconds = 60.0;
  int priority = 0;  // 0: SCHED_OTHER
  int cpu = -1;      // -1: no affinity
  std::uint64_t seed = 1;
  double gap_min_ms = 20.0;  // random pause between commands, uniform in [min, max]
  double gap_max_ms = 80.0;
  int heartbeat_timeout_ms = 0;  // drive heartbeat consumer timeout; 0: the production default (3 × 50 ms)
  bool lock_memory = false;
  std::string json;
};

constexpr const char* kUsage =
    "usage: carenav-can-latency [--seconds S] [--priority 0..99] [--cpu N|-1] [--seed N]\n"
    "                           [--gap-ms MIN MAX] [--heartbeat-timeout-ms MS] [--lock-memory] [--json FILE]\n"
    "  --priority and --cpu apply to the CAN thread and the monitor thread.\n"
    "  The measurement ends early if the client latches its safe state (e.g. a drive\n"
    "  heartbeat missed for 150 ms on a starved machine; --heartbeat-timeout-ms widens it).\n";

template <class T>
bool parse_number(std::string_view text, T& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc{} && ptr == end;
}

std::optional<Options> parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--lock-memory") {
      o.lock_memory = true;
      continue;
    }
    if (arg == "--help" || arg == "-h") return std::nullopt;
    if (i + 1 >= argc) {
      std::cerr << "carenav-can-latency: " << arg << " needs a value\n";
      return std::nullopt;
    }
    const std::string_view val = argv[++i];
    bool ok = true;
    if (arg == "--seconds") ok = parse_number(val, o.seconds) && o.seconds > 0 && o.seconds <= 86'400;
    else if (arg == "--priority") ok = parse_number(val, o.priority) && o.priority >= 0 && o.priority <= 99;
    else if (arg == "--cpu") ok = parse_number(val, o.cpu) && o.cpu >= -1;
    else if (arg == "--seed") ok = parse_number(val, o.seed);
    else if (arg == "--heartbeat-timeout-ms")
      ok = parse_number(val, o.heartbeat_timeout_ms) && o.heartbeat_timeout_ms >= 0 && o.heartbeat_timeout_ms <= 60'000;
    else if (arg == "--gap-ms") {
      ok = i + 1 < argc && parse_number(val, o.gap_min_ms) && parse_number(std::string_view(argv[++i]), o.gap_max_ms) &&
           o.gap_min_ms >= 1.0 && o.gap_max_ms >= o.gap_min_ms;
    } else if (arg == "--json") o.json = val;
    else {
      std::cerr << "carenav-can-latency: unknown option " << arg << '\n';
      return std::nullopt;
    }
    if (!ok) {
      std::cerr << "carenav-can-latency: bad value for " << arg << ": '" << val << "'\n";
      return std::nullopt;
    }
  }
  return o;
}

struct Summary {
  std::size_t count = 0;
  TimeNs p50 = 0, p99 = 0, max = 0, min = 0;
  double mean = 0;
};

// Nearest-rank percentiles of all samples (sorts a copy).
Summary exact(std::vector<TimeNs> v) {
  Summary s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto rank = [&](double p) {
    const auto r = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::clamp<std::size_t>(r, 1, v.size()) - 1];
  };
  s.p50 = rank(0.50);
  s.p99 = rank(0.99);
  s.min = v.front();
  s.max = v.back();
  double sum = 0;
  for (const TimeNs x : v) sum += static_cast<double>(x);
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

nlohmann::json to_json(const Summary& s) {
  return {{"count", s.count}, {"p50", s.p50}, {"p99", s.p99}, {"max", s.max}, {"min", s.min}, {"mean", s.mean}};
}

std::string us(TimeNs ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", static_cast<double>(ns) * 1e-3);
  return buf;
}

void row(const char* what, const Summary& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "  %-46s %7zu %10s %10s %10s\n", what, s.count, us(s.p50).c_str(), us(s.p99).c_str(),
                us(s.max).c_str());
  std::cout << buf;
}

void header(const char* title) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "  %-46s %7s %10s %10s %10s\n", "(µs)", "count", "p50", "p99", "max");
  std::cout << title << '\n' << buf;
}

std::int32_t get_i32(const std::uint8_t* p) {
  const std::uint32_t u = std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
                          (std::uint32_t{p[3]} << 24);
  return static_cast<std::int32_t>(u);
}

// What one run measured; every vector is sized before the threads start and
// written by one thread only, read by main after the joins.
struct Samples {
  // CAN thread
  std::vector<TimeNs> wakeup, compute;   // per cycle in the measurement window
  std::size_t cycles = 0;
  std::vector<TimeNs> fetch_wake;        // [k]: wake time of the cycle that took command k (0: none)
  std::vector<TimeNs> fetch_deadline;    // [k]: that cycle's deadline
  // monitor
  std::vector<TimeNs> sync_rx;           // monitor receive times of SYNC in the window
  std::size_t syncs = 0;
  std::vector<TimeNs> rpdo_rx;           // [k]: first RPDO1 carrying command k (0: not seen)
  std::uint64_t monitor_frames = 0;
  std::uint64_t monitor_overflow = 0;    // SYNCs past the buffer (not recorded)
  // commander
  std::vector<TimeNs> published;         // [k]: publish time of command k
  std::size_t commands = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Options> opt = parse(argc, argv);
  if (!opt) {
    std::cerr << kUsage;
    return 2;
  }
  const Options& o = *opt;
  try {
    RtSettingsReporter reporter(std::cerr);
    reporter.report(apply_process_settings({o.lock_memory}));
    MonotonicClock clock;

    // --- bus, nodes -------------------------------------------------------
    const std::filesystem::path socket_path =
        std::filesystem::temp_directory_path() / ("carenav-can-latency-" + std::to_string(::getpid()) + ".sock");
    can::VirtualBusHub hub;
    hub.start(socket_path.string());
    auto monitor_tr = can::VirtualBusTransport::connect(socket_path.string(), {.name = "monitor"});
    auto drives_tr = can::VirtualBusTransport::connect(socket_path.string(), {.name = "drives"});
    auto can_tr = can::VirtualBusTransport::connect(socket_path.string(), {.name = "carenav"});

    can::DriveBusConfig bus_cfg;  // defaults: nodes 1 and 2, SYNC 100 Hz
    bus_cfg.drive_heartbeat_timeout_ms = static_cast<std::uint16_t>(o.heartbeat_timeout_ms);
    std::vector<can::DriveEmulatorConfig> drive_cfgs(2);
    drive_cfgs[0].node_id = bus_cfg.left_node_id;
    drive_cfgs[1].node_id = bus_cfg.right_node_id;
    drive_cfgs[1].seed = 2;
    can::DriveEmulatorSet drives(drive_cfgs);
    can::Cia402Client client(bus_cfg);
    Wiring wiring(LaserScan{}, estimation::WorldSnapshot{});
    CanBusStage stage(wiring, client, *can_tr);
    const double counts_per_rad = bus_cfg.counts_per_radian();
    const auto raw_of = [&](double rad_s) {  // as the client scales 0x60FF (left wheel, not inverted)
      return static_cast<std::int32_t>(std::lround(rad_s * counts_per_rad / bus_cfg.velocity_unit));
    };

    // --- buffers ----------------------------------------------------------
    Samples s;
    const auto window_cycles = static_cast<std::size_t>(std::ceil(o.seconds * 1e9 / static_cast<double>(kCanPeriod)));
    const std::size_t max_commands = static_cast<std::size_t>(std::ceil(o.seconds * 1e3 / o.gap_min_ms)) + 16;
    s.wakeup.resize(window_cycles + 64);
    s.compute.resize(window_cycles + 64);
    s.sync_rx.resize(window_cycles + 64);
    s.fetch_wake.assign(max_commands + 1, 0);
    s.fetch_deadline.assign(max_commands + 1, 0);
    s.rpdo_rx.assign(max_commands + 1, 0);
    s.published.assign(max_commands + 1, 0);

    std::atomic<bool> stop{false}, measuring{false};
    std::atomic<std::uint64_t> pending{0};  // command index the monitor looks for (0: none)
    std::atomic<std::int32_t> pending_raw{0};
    std::atomic<std::uint64_t> seen{0};     // last command index the monitor saw in an RPDO1

    ThreadSettings rt_ts;
    rt_ts.priority = o.priority;
    if (o.cpu >= 0) rt_ts.cpus = {o.cpu};
    ApplyResult can_applied, monitor_applied;

    // --- drive emulator: 1 kHz on its own node ----------------------------
    std::thread drive_thread([&] {
      ThreadSettings ts;
      ts.name = "can-drives";
      reporter.report(apply_thread_settings(ts));
      PeriodicLoopConfig lc;
      lc.period = kDrivePeriod;
      lc.max_consecutive_overruns = 1 << 30;
      PeriodicLoop loop(clock, lc);
      can::FrameSink sink(256);
      can::RxFrame rx;
      loop.start(clock.now() + kDrivePeriod);
      while (!stop.load(std::memory_order_acquire)) {
        loop.wait_next();
        const TimeNs now = clock.now();
        sink.clear();
        while (drives_tr->receive(rx) == can::IoStatus::kOk) drives.on_frame(rx.frame, now, sink);
        drives.step(now, sink);
        for (const can_frame& f : sink) (void)drives_tr->send(f);
        (void)loop.end_cycle();
      }
    });

    // --- monitor: receives every frame, stamps it on receipt --------------
    std::thread monitor_thread([&] {
      ThreadSettings ts = rt_ts;
      ts.name = "can-monitor";
      monitor_applied = apply_thread_settings(ts);
      reporter.report(monitor_applied);
      pollfd pfd{monitor_tr->poll_fd(), POLLIN, 0};
      can::RxFrame rx;
      std::uint64_t handled = 0;
      const canid_t rpdo_left = can::cob::kRpdo1 + bus_cfg.left_node_id;
      while (!stop.load(std::memory_order_acquire)) {
        if (::poll(&pfd, 1, 20) <= 0) continue;
        while (monitor_tr->receive(rx) == can::IoStatus::kOk) {
          const TimeNs t = clock.now();
          ++s.monitor_frames;
          const canid_t id = rx.frame.can_id & CAN_SFF_MASK;
          if (id == can::cob::kSync && measuring.load(std::memory_order_acquire)) {
            if (s.syncs < s.sync_rx.size()) s.sync_rx[s.syncs++] = t;
            else ++s.monitor_overflow;
          } else if (id == rpdo_left && rx.frame.len >= 6) {
            const std::uint64_t k = pending.load(std::memory_order_acquire);
            if (k != 0 && k != handled && get_i32(&rx.frame.data[2]) == pending_raw.load(std::memory_order_relaxed)) {
              s.rpdo_rx[k] = t;
              handled = k;
              seen.store(k, std::memory_order_release);
            }
          }
        }
      }
    });

    // --- CAN thread: as Controller::run_threads runs the drive thread -----
    const TimeNs t0 = (clock.now() / kCanPeriod + 2) * kCanPeriod;
    std::thread can_thread([&] {
      ThreadSettings ts = rt_ts;
      ts.name = "can-loop";
      can_applied = apply_thread_settings(ts);
      reporter.report(can_applied);
      PeriodicLoopConfig lc;
      lc.period = kCanPeriod;
      lc.max_consecutive_overruns = 1 << 30;  // measure, never stop
      PeriodicLoop loop(clock, lc);
      loop.start(t0);
      std::uint64_t last_version = 0;
      while (!stop.load(std::memory_order_acquire)) {
        const TimeNs deadline = loop.wait_next();
        const TimeNs woke = loop.wake_time();
        stage.tick(deadline - t0);  // the controller's time base: nominal cycle time since t0
        const std::uint64_t v = wiring.wheel_command.version();
        if (v != last_version && v < s.fetch_wake.size()) {
          s.fetch_wake[v] = woke;
          s.fetch_deadline[v] = deadline;
        }
        last_version = v;
        if (measuring.load(std::memory_order_acquire) && s.cycles < s.wakeup.size()) {
          s.wakeup[s.cycles] = woke - deadline;
          s.compute[s.cycles] = clock.now() - woke;
          ++s.cycles;
        }
        (void)loop.end_cycle();
      }
    });

    // --- commander (this thread): waits for bring-up, then random commands --
    std::string failure;
    const TimeNs bringup_start = clock.now();
    while (!stage.enabled_once() && clock.now() - bringup_start < kBringUpTimeout) {
      clock.sleep_until(clock.now() + 5 * kNsPerMillisecond);
    }
    const TimeNs bringup = clock.now() - bringup_start;
    std::uint64_t lost = 0;
    TimeNs measured = 0;   // length of the measurement window
    bool ended_early = false;
    if (!stage.enabled_once()) {
      failure = "drives not enabled within " + std::to_string(kBringUpTimeout / kNsPerSecond) + " s";
    } else {
      Rng rng(o.seed);
      double target = 0.0;
      measuring.store(true, std::memory_order_release);
      const TimeNs begin = clock.now();
      const TimeNs end = begin + from_seconds(o.seconds);
      for (;;) {
        if (wiring.safety.latched()) {  // targets are zero from now on: nothing left to measure
          ended_early = true;
          break;
        }
        const double gap_ms = rng.uniform(o.gap_min_ms, o.gap_max_ms);
        const TimeNs at = clock.now() + static_cast<TimeNs>(gap_ms * 1e6);
        if (at >= end || s.commands + 1 >= s.published.size()) break;
        clock.sleep_until(at);
        double next = target;
        while (raw_of(next) == raw_of(target)) next = rng.uniform(-3.0, 3.0);  // rad/s; always a new value
        target = next;
        const std::uint64_t k = ++s.commands;  // = the mailbox version of this publish
        pending_raw.store(raw_of(target), std::memory_order_relaxed);
        pending.store(k, std::memory_order_release);
        WheelCommand& cmd = wiring.wheel_command.write_buffer();
        cmd.speeds = {target, -target};
        cmd.stamp = clock.now() - t0;
        s.published[k] = clock.now();
        wiring.wheel_command.publish();
        while (seen.load(std::memory_order_acquire) != k && clock.now() - s.published[k] < kRoundTripTimeout) {
          clock.sleep_until(clock.now() + 200'000);
        }
        if (seen.load(std::memory_order_acquire) != k && !wiring.safety.latched()) ++lost;
      }
      measuring.store(false, std::memory_order_release);
      measured = clock.now() - begin;
    }
    clock.sleep_until(clock.now() + 30 * kNsPerMillisecond);  // let the last RPDO land
    stop.store(true, std::memory_order_release);
    can_thread.join();
    monitor_thread.join();
    drive_thread.join();
    hub.stop();
    reporter.print_summary();

    // --- figures ----------------------------------------------------------
    std::vector<TimeNs> interval, jitter;
    for (std::size_t i = 1; i < s.syncs; ++i) {
      const TimeNs d = s.sync_rx[i] - s.sync_rx[i - 1];
      interval.push_back(d);
      jitter.push_back(std::abs(d - kCanPeriod));
    }
    std::vector<TimeNs> round_trip, after_wake, before_wake;
    for (std::size_t k = 1; k <= s.commands; ++k) {
      if (s.rpdo_rx[k] == 0) continue;
      round_trip.push_back(s.rpdo_rx[k] - s.published[k]);
      if (s.fetch_wake[k] != 0) {
        after_wake.push_back(s.rpdo_rx[k] - s.fetch_wake[k]);
        // Negative when the command was published after the cycle woke but before
        // the stage fetched it (the same cycle carried it): counted as 0 wait.
        before_wake.push_back(std::max<TimeNs>(0, s.fetch_wake[k] - s.published[k]));
      }
    }
    const Summary si = exact(interval), sj = exact(jitter), sw = exact({s.wakeup.begin(),
                                                                         s.wakeup.begin() + static_cast<std::ptrdiff_t>(s.cycles)});
    const Summary sc = exact({s.compute.begin(), s.compute.begin() + static_cast<std::ptrdiff_t>(s.cycles)});
    const Summary rt = exact(round_trip), ra = exact(after_wake), rb = exact(before_wake);
    std::uint64_t long_gaps = 0;  // a SYNC slot missing or late by more than half a period
    for (const TimeNs d : interval) long_gaps += d > kCanPeriod + kCanPeriod / 2 ? 1u : 0u;
    const auto& cs = client.status();
    const auto& cc = stage.counters();

    const auto sched = [&](const ApplyResult& a) { return a.ok ? std::string("as requested") : "refused (" + a.message + ")"; };
    std::cout << "carenav-can-latency: " << to_seconds(measured) << " s measured, CAN thread 100 Hz (PeriodicLoop + CanBusStage + "
              << "Cia402Client), drives 1 kHz, threaded virtual bus, seed " << o.seed << '\n'
              << "priority " << o.priority << (o.priority == 0 ? " (SCHED_OTHER)" : " (SCHED_FIFO)") << ", cpu " << o.cpu
              << "; CAN thread scheduling " << sched(can_applied) << "; monitor " << sched(monitor_applied)
              << "; hub and drive threads SCHED_OTHER\n"
              << "bring-up to Operation enabled: " << us(bringup) << " µs; drive heartbeat timeout "
              << bus_cfg.heartbeat_timeout_ms() << " ms\n";
    header("1. SYNC period jitter (monitor receive times of 0x080; period 10 ms)");
    row("SYNC interval", si);
    row("|SYNC interval - 10 ms|", sj);
    row("CAN thread wake-up latency (wake - deadline)", sw);
    row("CAN thread cycle compute time", sc);
    std::cout << "  intervals > 15 ms: " << long_gaps << "; client late SYNC slots: " << cs.late_syncs
              << "; monitor buffer overflow: " << s.monitor_overflow << '\n';
    // The round trip includes, by design, the wait for the next SYNC slot: the
    // client sends RPDOs only right after a SYNC, once per 10 ms cycle, so a
    // command published at a random moment waits 0..10 ms for the CAN thread's
    // next cycle. The second row is the part after that cycle's start (the
    // CAN thread's wake-up): drain, command, step, send, hub, monitor.
    header("2. Command -> RPDO round trip (publish to wiring.wheel_command -> first RPDO1 0x201 seen)");
    row("command published -> RPDO1 seen", rt);
    row("  of which: waiting for the CAN cycle", rb);
    row("  of which: CAN cycle wake -> RPDO1 seen", ra);
    std::cout << "  commands " << s.commands << ", not seen within " << kRoundTripTimeout / kNsPerMillisecond
              << " ms: " << lost << '\n'
              << "bus: tx " << cc.tx_frames << ", rx " << cc.rx_frames << ", tx failed " << cc.tx_failed << ", syncs "
              << cs.syncs << ", rpdos " << cs.rpdos << ", lost TPDOs " << cs.lost_tpdos << ", monitor frames "
              << s.monitor_frames << ", phase " << can::to_string(cs.phase) << '\n';
    if (wiring.safety.latched()) {
      std::cout << (ended_early ? "measurement ended early, " : "") << "SAFE STATE: " << to_string(wiring.safety.reason()) << " (" << wiring.safety.detail() << ")\n";
    }

    if (failure.empty() && si.count == 0) failure = "no SYNC interval measured";
    if (failure.empty() && rt.count == 0) failure = "no command -> RPDO round trip measured";

    if (!o.json.empty()) {
      const nlohmann::json j = {
          {"seconds", o.seconds},
          {"measured_s", to_seconds(measured)},
          {"ended_early", ended_early},
          {"heartbeat_timeout_ms", bus_cfg.heartbeat_timeout_ms()},
          {"priority", o.priority},
          {"cpu", o.cpu},
          {"seed", o.seed},
          {"can_thread_settings_applied", can_applied.ok},
          {"can_thread_settings_message", can_applied.message},
          {"bringup_ns", bringup},
          {"sync_interval_ns", to_json(si)},
          {"sync_jitter_ns", to_json(sj)},
          {"can_wakeup_latency_ns", to_json(sw)},
          {"can_compute_time_ns", to_json(sc)},
          {"sync_intervals_over_15ms", long_gaps},
          {"late_syncs", cs.late_syncs},
          {"command_to_rpdo_ns", to_json(rt)},
          {"command_wait_for_cycle_ns", to_json(rb)},
          {"cycle_wake_to_rpdo_ns", to_json(ra)},
          {"commands", s.commands},
          {"commands_lost", lost},
          {"safe_state", wiring.safety.latched()},
          {"failure", failure},
      };
      std::ofstream f(o.json);
      f << j.dump(2) << '\n';
      if (!f) {
        std::cerr << "carenav-can-latency: cannot write " << o.json << '\n';
        return 1;
      }
    }
    if (!failure.empty()) {
      std::cout << "carenav-can-latency: FAILED: " << failure << '\n';
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cout << "carenav-can-latency: FAILED: " << e.what() << '\n';
    return 1;
  }
}
