#pragma once
// The carenav executable as a child process (ChildProcess: environment, output
// file, signals, bounded waits) and a test configuration for it.
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "child_process.hpp"

namespace carenav::testing {

/// A copy of config/sim.yaml that works from any folder (absolute map path) and
/// uses normal scheduling: a shared test machine is no place for SCHED_FIFO.
inline std::filesystem::path write_test_config(const std::filesystem::path& dir) {
  std::ifstream in(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string yaml = ss.str();
  yaml = std::regex_replace(yaml, std::regex("\nmap: maps/"), "\nmap: " + std::string(CARENAV_SOURCE_DIR) + "/config/maps/");
  yaml = std::regex_replace(yaml, std::regex("priority: [0-9]+"), "priority: 0");
  const auto path = dir / "service-test.yaml";
  std::ofstream(path) << yaml;
  return path;
}

/// carenav without the service manager's variables of the test's own environment.
class CarenavProcess : public ChildProcess {
 public:
  /// env: extra NAME=VALUE entries; with_watchdog_pid adds WATCHDOG_PID=<child pid>.
  CarenavProcess(const std::vector<std::string>& args, const std::vector<std::string>& env,
                 const std::filesystem::path& output, bool with_watchdog_pid = false)
      : ChildProcess(CARENAV_BIN, args, output, env, {"NOTIFY_SOCKET=", "WATCHDOG_"},
                     with_watchdog_pid ? "WATCHDOG_PID" : "") {}
};

}  // namespace carenav::testing
