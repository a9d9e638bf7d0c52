#include "carenav/hal/can/can_transport.hpp"

namespace carenav::hal::can {

const char* to_string(IoStatus s) {
  switch (s) {
    case IoStatus::kOk: return "ok";
    case IoStatus::kWouldBlock: return "would-block";
    case IoStatus::kBusOff: return "bus-off";
    case IoStatus::kClosed: return "closed";
    case IoStatus::kError: return "error";
  }
  return "unknown";
}

}  // namespace carenav::hal::can
