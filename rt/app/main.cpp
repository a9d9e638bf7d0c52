// carenav: the navigation controller's entry point (the service's ExecStart).
#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "carenav/rt/cli.hpp"
#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"
#include "carenav/rt/report.hpp"
#include "carenav/rt/version.hpp"

namespace {

std::atomic<bool> g_stop{false};  // the one global: a signal handler has nowhere else to write
static_assert(std::atomic<bool>::is_always_lock_free, "signal handler needs a lock-free flag");

extern "C" void on_signal(int) { g_stop.store(true); }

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

  // Everything that can be wrong with the configuration fails here, before any
  // thread starts or any wheel is commanded.
  std::unique_ptr<Controller> controller;
  try {
    ControllerConfig cfg = load_controller_config(opts->config);
    if (opts->seed) cfg.seed = *opts->seed;
    if (opts->duration_s) cfg.duration_s = *opts->duration_s;
    controller = std::make_unique<Controller>(cfg);
  } catch (const carenav::ConfigError& e) {
    std::cerr << "carenav: configuration error\n" << e.what() << "\n";
    return kExitUsage;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  RunOptions run;
  run.realtime = opts->realtime;
  run.stop = &g_stop;
  if (!opts->quiet) run.log = [](const std::string& line) { std::cout << line << std::endl; };

  RunResult result;
  try {
    if (!opts->quiet) {
      std::cout << "carenav " << version() << ": " << opts->config << ", seed " << controller->config().seed << ", "
                << (opts->realtime ? "real time" : "fast (deterministic)") << ", up to "
                << controller->config().duration_s << " s" << std::endl;
    }
    result = controller->run(run);
  } catch (const std::exception& e) {
    std::cerr << "carenav: runtime failure: " << e.what() << "\n";
    return kExitFailure;
  }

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
