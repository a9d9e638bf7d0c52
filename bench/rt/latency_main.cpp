// carenav-latency: runs a PeriodicLoop on CLOCK_MONOTONIC and reports its
// wake-up latency (actual wake − deadline) and compute time, optionally with
// SCHED_FIFO, CPU affinity and mlockall, as the controller's planner would run.
//
//   carenav-latency --rate-hz 10 --duration-s 60 --priority 80 --cpu 1 --json out.json
//
// Exact percentiles come from every sample (kept in a buffer sized before the
// loop starts); the histogram figures are those the controller itself reports.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "carenav/rt/clock.hpp"
#include "carenav/rt/periodic_loop.hpp"
#include "carenav/rt/thread_settings.hpp"

namespace {

using namespace carenav;
using namespace carenav::rt;

struct Options {
  double rate_hz = 10.0;
  double duration_s = 60.0;
  int priority = 0;    // 0: SCHED_OTHER
  int cpu = -1;        // -1: no affinity
  double work_us = 0;  // busy work per cycle, to see compute time and overruns
  bool lock_memory = false;
  std::string json;
};

constexpr const char* kUsage =
    "usage: carenav-latency [--rate-hz HZ] [--duration-s S] [--priority 0..99] [--cpu N|-1]\n"
    "                       [--work-us US] [--lock-memory] [--json FILE]\n";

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
      std::cerr << "carenav-latency: " << arg << " needs a value\n";
      return std::nullopt;
    }
    const std::string_view val = argv[++i];
    bool ok = true;
    if (arg == "--rate-hz") ok = parse_number(val, o.rate_hz) && o.rate_hz > 0 && o.rate_hz <= 100'000;
    else if (arg == "--duration-s") ok = parse_number(val, o.duration_s) && o.duration_s > 0;
    else if (arg == "--priority") ok = parse_number(val, o.priority) && o.priority >= 0 && o.priority <= 99;
    else if (arg == "--cpu") ok = parse_number(val, o.cpu) && o.cpu >= -1;
    else if (arg == "--work-us") ok = parse_number(val, o.work_us) && o.work_us >= 0;
    else if (arg == "--json") o.json = val;
    else {
      std::cerr << "carenav-latency: unknown option " << arg << '\n';
      return std::nullopt;
    }
    if (!ok) {
      std::cerr << "carenav-latency: bad value for " << arg << ": '" << val << "'\n";
      return std::nullopt;
    }
  }
  return o;
}

struct Summary {
  TimeNs p50 = 0, p99 = 0, p999 = 0, max = 0, min = 0;
  double mean = 0;
};

// Nearest-rank percentiles of all samples (sorts a copy).
Summary exact(std::vector<TimeNs> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto rank = [&](double p) {
    const auto r = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::clamp<std::size_t>(r, 1, v.size()) - 1];
  };
  s.p50 = rank(0.50);
  s.p99 = rank(0.99);
  s.p999 = rank(0.999);
  s.min = v.front();
  s.max = v.back();
  double sum = 0;
  for (const TimeNs x : v) sum += static_cast<double>(x);
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

nlohmann::json to_json(const Summary& s, const LatencyHistogram& h) {
  return {{"p50", s.p50},   {"p99", s.p99},   {"p999", s.p999},
          {"min", s.min},   {"max", s.max},   {"mean", s.mean},
          {"histogram_p50", h.percentile(0.5)}, {"histogram_p99", h.percentile(0.99)},
          {"histogram_max", h.max()}};
}

std::string us(TimeNs ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", static_cast<double>(ns) * 1e-3);
  return buf;
}

void print_line(const char* what, const Summary& s, const LatencyHistogram& h) {
  std::cout << what << " (µs): p50 " << us(s.p50) << "  p99 " << us(s.p99) << "  p99.9 " << us(s.p999)
            << "  max " << us(s.max) << "  min " << us(s.min) << "  mean " << us(static_cast<TimeNs>(s.mean))
            << "   [histogram p50 ≤" << us(h.percentile(0.5)) << " p99 ≤" << us(h.percentile(0.99)) << "]\n";
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Options> opt = parse(argc, argv);
  if (!opt) {
    std::cerr << kUsage;
    return 2;
  }
  const Options& o = *opt;

  RtSettingsReporter reporter(std::cerr);
  reporter.report(apply_process_settings({o.lock_memory}));

  MonotonicClock clock;
  PeriodicLoopConfig cfg;
  cfg.period = hz_to_period(o.rate_hz);
  cfg.max_consecutive_overruns = 1 << 30;  // measure, never stop
  PeriodicLoop loop(clock, cfg);
  const auto cycles = static_cast<std::size_t>(std::llround(o.duration_s * o.rate_hz));
  std::vector<TimeNs> wakeup(cycles), compute(cycles);  // sized before the loop: no allocation in it
  const auto work_ns = static_cast<TimeNs>(o.work_us * 1e3);

  ThreadSettings ts;
  ts.name = "latency-loop";
  ts.priority = o.priority;
  if (o.cpu >= 0) ts.cpus = {o.cpu};
  ApplyResult applied;

  std::cout << "carenav-latency: " << cycles << " cycles at " << o.rate_hz << " Hz (" << o.duration_s
            << " s), priority " << o.priority << ", cpu " << o.cpu << (o.lock_memory ? ", mlockall" : "")
            << '\n' << std::flush;
  std::thread worker([&] {
    applied = apply_thread_settings(ts);
    reporter.report(applied);
    loop.start((clock.now() / cfg.period + 1) * cfg.period);
    for (std::size_t i = 0; i < cycles; ++i) {
      const TimeNs deadline = loop.wait_next();
      const TimeNs woke = loop.wake_time();
      while (clock.now() - woke < work_ns) {
      }
      wakeup[i] = woke - deadline;
      compute[i] = clock.now() - woke;
      (void)loop.end_cycle();
    }
  });
  worker.join();
  reporter.print_summary();

  const LoopStats st = loop.stats();
  const Summary w = exact(wakeup);
  const Summary c = exact(compute);
  std::cout << "scheduling: " << (applied.ok ? "as requested" : "refused (" + applied.message + ")") << '\n';
  print_line("wake-up latency", w, loop.wakeup_latency());
  print_line("compute time   ", c, loop.compute_time());
  std::cout << "cycles " << st.cycles << ", overruns " << st.overruns << ", skipped slots " << st.skipped_slots
            << '\n';

  if (!o.json.empty()) {
    const nlohmann::json j = {
        {"rate_hz", o.rate_hz},
        {"duration_s", o.duration_s},
        {"priority", o.priority},
        {"cpu", o.cpu},
        {"lock_memory", o.lock_memory},
        {"work_us", o.work_us},
        {"settings_applied", applied.ok},
        {"settings_message", applied.message},
        {"cycles", st.cycles},
        {"overruns", st.overruns},
        {"skipped_slots", st.skipped_slots},
        {"wakeup_latency_ns", to_json(w, loop.wakeup_latency())},
        {"compute_time_ns", to_json(c, loop.compute_time())},
    };
    std::ofstream f(o.json);
    f << j.dump(2) << '\n';
    if (!f) {
      std::cerr << "carenav-latency: cannot write " << o.json << '\n';
      return 1;
    }
  }
  return 0;
}
