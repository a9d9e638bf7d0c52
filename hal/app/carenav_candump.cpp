// carenav-candump: candump-style monitor (`candump -t a` lines) of the virtual CAN
// bus or a SocketCAN interface. Error frames are shown (all classes).
//
//   carenav-candump [--count N] BUS [FILTER...]
//     BUS: PATH or virtual:PATH (a running carenav-canbus), or socketcan:IFNAME
//     FILTER: <id>:<mask> or <id>~<mask> (inverted), hexadecimal, as candump
//   Exits after N frames (--count), on SIGINT/SIGTERM, or when the bus closes.
#include <poll.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/hal/can/can_frame_util.hpp"
#include "carenav/hal/can/socketcan_transport.hpp"
#include "carenav/hal/can/virtual_bus_transport.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int usage(const std::string& msg) {
  if (!msg.empty()) std::cerr << "carenav-candump: " << msg << '\n';
  std::cerr << "usage: carenav-candump [--count N] PATH|virtual:PATH|socketcan:IFNAME [ID:MASK|ID~MASK...]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace carenav::hal::can;
  std::string bus;
  std::vector<can_filter> filters;
  long long count = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--count" && i + 1 < argc) {
      char* end = nullptr;
      count = std::strtoll(argv[++i], &end, 10);
      if (*end != '\0' || count < 1) return usage("--count needs a positive integer");
    } else if (a == "--help" || a == "-h") {
      usage("");
      return 0;
    } else if (bus.empty()) {
      bus = a;
    } else {
      const auto f = parse_filter(a);
      if (!f) return usage("bad filter '" + a + "' (expected <id>:<mask> or <id>~<mask>, hexadecimal)");
      filters.push_back(*f);
    }
  }
  if (bus.empty()) return usage("no bus given");

  std::unique_ptr<CanTransport> can;
  std::string label = "vbus";
  try {
    if (bus.starts_with("socketcan:")) {
      label = bus.substr(10);
      can = std::make_unique<SocketCanTransport>(label);
    } else {
      VirtualNodeOptions opt;
      opt.name = "candump";
      can = VirtualBusTransport::connect(bus.starts_with("virtual:") ? bus.substr(8) : bus, opt);
    }
  } catch (const carenav::ConfigError& e) {
    std::cerr << "carenav-candump: " << e.what() << '\n';
    return 1;
  }
  if (!filters.empty()) can->set_filters(filters);
  can->set_error_mask(CAN_ERR_MASK);
  if (!can->last_error().empty()) {
    std::cerr << "carenav-candump: " << can->last_error() << '\n';
    return 1;
  }
  // Filters and error mask are set (sent before this line), so tools and tests
  // can wait for it before they send.
  std::cerr << "carenav-candump: listening on " << bus << std::endl;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // a line per frame, also into pipes

  long long printed = 0;
  while (g_stop == 0 && (count < 0 || printed < count)) {
    RxFrame rx;
    const IoStatus st = can->receive(rx);
    if (st == IoStatus::kOk) {
      std::printf("%s\n", format_candump(rx, label).c_str());
      ++printed;
      continue;
    }
    if (st == IoStatus::kClosed) {
      std::cerr << "carenav-candump: the bus closed\n";
      return 0;
    }
    if (st == IoStatus::kError) {
      std::cerr << "carenav-candump: receive failed\n";
      return 1;
    }
    pollfd p{can->poll_fd(), POLLIN, 0};
    (void)::poll(&p, 1, 200);
  }
  return 0;
}
