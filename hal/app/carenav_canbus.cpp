// carenav-canbus: the userspace virtual CAN bus hub, for machines without kernel
// CAN support (vcan semantics over a Unix SOCK_SEQPACKET socket), and its control
// client for tests and engineers.
//
//   carenav-canbus --socket PATH [--drop P] [--delay-ms D] [--seed S] [--max-nodes N]
//       serves PATH until SIGINT/SIGTERM, then removes it and prints the counters.
//   carenav-canbus --socket PATH --ctl COMMAND
//       COMMAND: busoff | recover | error-frame [CLASSES_HEX [BYTE_HEX...]] |
//                drop P | delay MS | stats
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <pthread.h>

#include "carenav/core/validation.hpp"
#include "carenav/hal/can/virtual_bus_control.hpp"
#include "carenav/hal/can/virtual_bus_hub.hpp"

namespace {

using namespace carenav::hal::can;

int usage(const char* msg) {
  if (msg != nullptr) std::cerr << "carenav-canbus: " << msg << '\n';
  std::cerr << "usage: carenav-canbus --socket PATH [--drop P] [--delay-ms D] [--seed S] [--max-nodes N]\n"
               "       carenav-canbus --socket PATH --ctl busoff|recover|error-frame [CLASSES_HEX [BYTES_HEX...]]|"
               "drop P|delay MS|stats\n";
  return 2;
}

bool parse_double(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

bool parse_u64(const std::string& s, std::uint64_t& out, int base = 10) {
  if (s.empty() || s[0] == '-') return false;
  char* end = nullptr;
  out = std::strtoull(s.c_str(), &end, base);
  return end == s.c_str() + s.size();
}

int run_ctl(const std::string& path, const std::vector<std::string>& cmd) {
  VirtualBusControl ctl(path);
  const std::string& op = cmd[0];
  if (op == "busoff" && cmd.size() == 1) {
    ctl.bus_off();
  } else if (op == "recover" && cmd.size() == 1) {
    ctl.recover();
  } else if (op == "error-frame" && cmd.size() <= 10) {
    std::uint64_t classes = CAN_ERR_CRTL;
    std::array<std::uint8_t, 8> data{};
    data[1] = CAN_ERR_CRTL_RX_WARNING;
    if (cmd.size() >= 2) {
      if (!parse_u64(cmd[1], classes, 16) || classes == 0 || classes > CAN_ERR_MASK) {
        return usage("error-frame: CLASSES_HEX must be a CAN_ERR_* mask, e.g. 4 (controller) or 40 (bus-off)");
      }
      data = {};
    }
    for (std::size_t i = 2; i < cmd.size(); ++i) {
      std::uint64_t b = 0;
      if (!parse_u64(cmd[i], b, 16) || b > 0xFF) return usage("error-frame: data bytes are hexadecimal 00..FF");
      data[i - 2] = static_cast<std::uint8_t>(b);
    }
    ctl.error_frame(static_cast<can_err_mask_t>(classes), data);
  } else if (op == "drop" && cmd.size() == 2) {
    double p = 0;
    if (!parse_double(cmd[1], p) || !(p >= 0.0 && p <= 1.0)) return usage("drop: P must be in [0, 1]");
    ctl.set_drop_probability(p);
  } else if (op == "delay" && cmd.size() == 2) {
    double ms = 0;
    if (!parse_double(cmd[1], ms) || !(ms >= 0.0 && ms < 1e9)) return usage("delay: MS must be >= 0");
    ctl.set_delay(carenav::from_seconds(ms * 1e-3));
  } else if (op == "stats" && cmd.size() == 1) {
    std::vector<HubNodeStats> nodes;
    const HubStats s = ctl.stats(&nodes);
    std::cout << format_stats(s, nodes);
    return 0;
  } else {
    return usage(("unknown control command '" + op + "'").c_str());
  }
  std::cout << "ok\n";
  return 0;
}

int run_hub(const std::string& path, const VirtualBusConfig& config) {
  // Block the signals before the hub thread starts so that only sigwait sees them.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  VirtualBusHub hub(config);
  hub.start(path);
  std::cerr << "carenav-canbus: serving " << path << " (drop " << config.drop_probability << ", delay "
            << carenav::to_seconds(config.delay) * 1e3 << " ms, seed " << config.seed << ")" << std::endl;
  int sig = 0;
  sigwait(&set, &sig);
  hub.stop();
  const auto nodes = hub.node_stats();
  std::cerr << "carenav-canbus: signal " << sig << ", stopped\n" << format_stats(hub.stats(), nodes);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  carenav::hal::can::VirtualBusConfig config;
  std::vector<std::string> ctl;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--socket" && has_value) {
      path = argv[++i];
    } else if (a == "--drop" && has_value) {
      if (!parse_double(argv[++i], config.drop_probability)) return usage("--drop needs a number");
    } else if (a == "--delay-ms" && has_value) {
      double ms = 0;
      if (!parse_double(argv[++i], ms) || !(ms >= 0.0 && ms < 1e9)) return usage("--delay-ms needs a number >= 0");
      config.delay = carenav::from_seconds(ms * 1e-3);
    } else if (a == "--seed" && has_value) {
      if (!parse_u64(argv[++i], config.seed)) return usage("--seed needs an unsigned integer");
    } else if (a == "--max-nodes" && has_value) {
      std::uint64_t n = 0;
      if (!parse_u64(argv[++i], n) || n > 1024) return usage("--max-nodes needs an integer in [1, 1024]");
      config.max_nodes = static_cast<int>(n);
    } else if (a == "--ctl" && has_value) {
      for (++i; i < argc; ++i) ctl.emplace_back(argv[i]);
    } else if (a == "--help" || a == "-h") {
      usage(nullptr);
      return 0;
    } else {
      return usage(("unknown or incomplete option '" + a + "'").c_str());
    }
  }
  if (path.empty()) return usage("--socket PATH is required");
  try {
    return ctl.empty() ? run_hub(path, config) : run_ctl(path, ctl);
  } catch (const carenav::ConfigError& e) {
    std::cerr << "carenav-canbus: " << e.what() << '\n';
    return 1;
  }
}
