// carenav: the navigation controller's entry point (the service's ExecStart).
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "carenav/rt/cli.hpp"
#include "carenav/rt/clock.hpp"
#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"
#include "carenav/rt/replay.hpp"
#include "carenav/rt/report.hpp"
#include "carenav/rt/service_notifier.hpp"
#include "carenav/rt/version.hpp"

namespace {

std::atomic<bool> g_stop{false};  // the one global: a signal handler has nowhere else to write
static_assert(std::atomic<bool>::is_always_lock_free, "signal handler needs a lock-free flag");

// Async-signal-safe: one store to a lock-free atomic, nothing else. The
// controller's main loop polls the flag, ramps the wheels down and returns;
// STOPPING=1 and the report come from the main thread, not from here.
extern "C" void on_signal(int) { g_stop.store(true); }

// sigaction, not std::signal: defined semantics (no reset to SIG_DFL after the
// first signal, so a second SIGTERM during the ramp-down cannot kill us
// half-way), SA_RESTART so blocking reads in device threads are restarted
// instead of failing with EINTR, and both signals masked while the handler runs.
bool install_stop_handlers(std::string& error) {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sa.sa_flags = SA_RESTART;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  for (const int sig : {SIGINT, SIGTERM}) {
    if (sigaction(sig, &sa, nullptr) != 0) {
      error = std::string("sigaction(") + (sig == SIGINT ? "SIGINT" : "SIGTERM") + "): " + std::strerror(errno);
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace carenav::rt;
  std::string error;
  const auto opts = parse_cli(std::vector<std::string>(argv + 1, argv + argc), error);
  if (!opts) {
    std::cerr << "carenav: " << error << "\n\n" << usage_text();
    return kExitUsage;
  }
  if (opts->help) {
    std::cout << usage_text();
    return kExitOk;
  }
  if (opts->version) {
    std::cout << "carenav " << version() << "\n";
    return kExitOk;
  }

  if (!opts->replay.empty()) {
    try {
      ReplayOptions ro;
      ro.log = opts->replay;
      ro.config = opts->config;
      ro.seed = opts->seed;
      ro.duration_s = opts->duration_s;
      const ReplayResult r = replay_log(ro);
      const std::string text = r.text(ro.log);
      (r.damaged ? std::cerr : std::cout) << text;
      return r.exit_code();
    } catch (const carenav::ConfigError& e) {
      std::cerr << "carenav: configuration error\n" << e.what() << "\n";
      return kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << "carenav: replay: " << e.what() << "\n";
      return kExitFailure;
    }
  }

  // Under systemd (Type=notify) these go to the manager; otherwise no-ops.
  ServiceNotifier service;
  // Handlers first: a SIGTERM while the map loads must not kill us with the
  // default action (exit by signal, which systemd counts as a failure).
  if (!install_stop_handlers(error)) {
    std::cerr << "carenav: " << error << "\n";
    return kExitFailure;
  }
  service.status("loading " + opts->config);

  // Everything that can be wrong with the configuration fails here, before any
  // thread starts or any wheel is commanded.
  std::unique_ptr<Controller> controller;
  try {
    ControllerConfig cfg = load_controller_config(opts->config);
    if (opts->seed) cfg.seed = *opts->seed;
    if (opts->duration_s) cfg.duration_s = *opts->duration_s;
    controller = std::make_unique<Controller>(cfg);
  } catch (const carenav::ConfigError& e) {
    // Exit 2: the unit's RestartPreventExitStatus=2 keeps systemd from
    // restarting a broken configuration in a loop.
    std::cerr << "carenav: configuration error\n" << e.what() << "\n";
    service.status("configuration error in " + opts->config);
    return kExitUsage;
  } catch (const std::exception& e) {
    // Anything else at start-up (a device that does not open, no memory) may
    // pass: exit 1, and Restart=on-failure tries again.
    std::cerr << "carenav: start-up failure: " << e.what() << "\n";
    service.status(std::string("start-up failure: ") + e.what());
    return kExitFailure;
  }

  RunOptions run;
  run.realtime = opts->realtime;
  run.log_file = opts->log;
  run.stop = &g_stop;
  if (!opts->quiet) run.log = [](const std::string& line) { std::cout << line << std::endl; };
  // The controller calls these from its main thread (this thread's callee), so
  // `service` needs no locking. WATCHDOG=1 only while the planner loop is
  // healthy: a stuck or overrunning loop stops the pings and systemd restarts us.
  MonotonicClock monotonic;
  run.on_ready = [&service] { service.ready("running"); };
  run.on_healthy = [&service, &monotonic] { service.watchdog(monotonic.now()); };
  run.on_status = [&service](const std::string& text) { service.status(text); };
  run.on_stopping = [&service] { service.stopping("stopping: ramping the wheels down"); };
  service.status("starting " + std::string(opts->realtime ? "(real time)" : "(fast)"));

  RunResult result;
  try {
    if (!opts->quiet) {
      std::cout << "carenav " << version() << ": " << opts->config << ", seed " << controller->config().seed << ", "
                << (opts->realtime ? "real time" : "fast (deterministic)") << ", up to "
                << controller->config().duration_s << " s" << std::endl;
    }
    result = controller->run(run);
  } catch (const carenav::ConfigError& e) {
    // A configuration the chosen mode cannot run (a real device in --fast): still
    // before any wheel moved.
    std::cerr << "carenav: configuration error\n" << e.what() << "\n";
    service.stopping("configuration error");
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "carenav: runtime failure: " << e.what() << "\n";
    service.stopping(std::string("runtime failure: ") + e.what());
    return kExitFailure;
  }
  // A run that ended by itself (goal, timeout, fault) never saw on_stopping;
  // stopping() is sent once, so after a signal this is a no-op.
  service.stopping(std::string("finished: ") + to_string(result.outcome));

  print_report(result, std::cout);
  if (!opts->summary.empty()) {
    const std::filesystem::path json = opts->summary;
    if (json.has_parent_path()) std::filesystem::create_directories(json.parent_path());
    std::ofstream(json) << summary_json(result);
    std::cout << "  summary: " << json.string() << "\n";
    if (controller->config().write_png) {
      std::filesystem::path png = json;
      png.replace_extension(".png");
      if (write_run_png(result, controller->map(), png, error)) std::cout << "  picture: " << png.string() << "\n";
      else std::cerr << "carenav: " << error << "\n";
    }
  }
  switch (result.outcome) {
    case Outcome::Goal:
    case Outcome::PatrolDone:
    case Outcome::Stopped: return kExitOk;
    default: return kExitFailure;
  }
}
