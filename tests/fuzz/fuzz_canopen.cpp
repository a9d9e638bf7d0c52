// libFuzzer target for the CANopen layer: arbitrary bytes become CAN frames fed to
// every decoder, to a Cia402Client and to a two-drive DriveEmulatorSet, with time
// advancing between frames. Nothing may crash, read out of bounds or hang.
//
// Input layout, repeated: [id lo][id hi | flags in bits 5..7][dlc][dt ms][8 data bytes].
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "carenav/hal/can/canopen_codec.hpp"
#include "carenav/hal/can/cia402_client.hpp"
#include "carenav/hal/can/drive_emulator.hpp"

namespace {

using namespace carenav::hal::can;

void decode_everything(const can_frame& f) {
  NmtMessage nmt;
  (void)decode_nmt(f, nmt);
  (void)decode_sync(f);
  Heartbeat hb;
  (void)decode_heartbeat(f, hb);
  Emcy e;
  (void)decode_emcy(f, e);
  std::uint8_t node = 0;
  SdoMessage m;
  if (decode_sdo_request(f, node, m) == DecodeError::kOk) (void)encode_sdo_request(node, m);
  if (decode_sdo_response(f, node, m) == DecodeError::kOk) (void)sdo_abort_text(m.abort_code);
  (void)classify(f);
  (void)classify_error_frame(f);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  DriveBusConfig bus;
  bus.sdo_timeout = 0.01;
  DriveEmulatorConfig a;
  a.node_id = 1;
  DriveEmulatorConfig b = a;
  b.node_id = 2;
  Cia402Client client(bus);
  DriveEmulatorSet drives({a, b});
  FrameSink client_out(64), drive_out(512);
  carenav::TimeNs now = 0;
  client.start(now);

  constexpr std::size_t kRecord = 12;
  for (std::size_t off = 0; off + kRecord <= size; off += kRecord) {
    const std::uint8_t* r = data + off;
    can_frame f{};
    f.can_id = static_cast<canid_t>(r[0] | ((r[1] & 0x07u) << 8));
    if ((r[1] & 0x20u) != 0) f.can_id |= CAN_RTR_FLAG;
    if ((r[1] & 0x40u) != 0) f.can_id |= CAN_ERR_FLAG;
    if ((r[1] & 0x80u) != 0) f.can_id |= CAN_EFF_FLAG;
    f.len = r[2];  // may exceed 8: decoders must refuse it
    std::memcpy(f.data, r + 4, 8);
    now += static_cast<carenav::TimeNs>(r[3]) * 1'000'000;

    decode_everything(f);
    client.on_frame(RxFrame{f, now});
    drives.on_frame(f, now, drive_out);
    drives.step(now, drive_out);
    client.step(now, client_out);
    // Let the two sides talk too, so deep states are reachable.
    for (const can_frame& c : client_out) drives.on_frame(c, now, drive_out);
    client_out.clear();
    for (const can_frame& d : drive_out) client.on_frame(RxFrame{d, now});
    drive_out.clear();
    if ((r[3] & 0x80u) != 0) (void)client.fault_reset();
    if ((r[2] & 0x80u) != 0) client.set_wheel_velocity(static_cast<double>(r[4]) - 128.0, static_cast<double>(r[5]));
  }
  (void)client.status();
  return 0;
}
