#include <gtest/gtest.h>

#include <linux/can/error.h>

#include <cstring>

#include "carenav/hal/can/canopen_codec.hpp"

namespace carenav::hal::can {
namespace {

can_frame raw(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  can_frame f{};
  f.can_id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (auto b : bytes) f.data[i++] = b;
  return f;
}

TEST(CanopenCodec, NmtRoundTripAndRejects) {
  const can_frame f = encode_nmt(NmtCommand::kResetCommunication, 5);
  EXPECT_EQ(f.can_id, 0x000u);
  EXPECT_EQ(f.len, 2);
  NmtMessage m;
  ASSERT_EQ(decode_nmt(f, m), DecodeError::kOk);
  EXPECT_EQ(m.command, NmtCommand::kResetCommunication);
  EXPECT_EQ(m.node, 5);
  EXPECT_EQ(decode_nmt(raw(0, {0x01}), m), DecodeError::kWrongDlc);
  EXPECT_EQ(decode_nmt(raw(0, {0x03, 0x01}), m), DecodeError::kBadCommand);
  EXPECT_EQ(decode_nmt(raw(0, {0x01, 0x80}), m), DecodeError::kWrongId);
  EXPECT_EQ(decode_nmt(raw(0x001, {0x01, 0x01}), m), DecodeError::kWrongId);
  can_frame ext = f;
  ext.can_id |= CAN_EFF_FLAG;
  EXPECT_EQ(decode_nmt(ext, m), DecodeError::kNotStandard);
  can_frame rtr = f;
  rtr.can_id |= CAN_RTR_FLAG;
  EXPECT_EQ(decode_nmt(rtr, m), DecodeError::kNotStandard);
  can_frame bad_len = f;
  bad_len.len = 9;
  EXPECT_EQ(decode_nmt(bad_len, m), DecodeError::kNotStandard);
}

TEST(CanopenCodec, SyncAcceptsOptionalCounterOnly) {
  EXPECT_EQ(encode_sync().can_id, 0x080u);
  EXPECT_EQ(decode_sync(encode_sync()), DecodeError::kOk);
  EXPECT_EQ(decode_sync(raw(0x80, {7})), DecodeError::kOk);
  EXPECT_EQ(decode_sync(raw(0x80, {7, 8})), DecodeError::kWrongDlc);
  EXPECT_EQ(decode_sync(raw(0x81, {})), DecodeError::kWrongId);
}

TEST(CanopenCodec, HeartbeatRoundTripAndRejects) {
  Heartbeat hb;
  ASSERT_EQ(decode_heartbeat(encode_heartbeat(127, NmtState::kPreOperational), hb), DecodeError::kOk);
  EXPECT_EQ(hb.node, 127);
  EXPECT_EQ(hb.state, NmtState::kPreOperational);
  EXPECT_EQ(encode_heartbeat(3, NmtState::kBootUp).can_id, 0x703u);
  EXPECT_EQ(decode_heartbeat(raw(0x703, {}), hb), DecodeError::kWrongDlc);
  EXPECT_EQ(decode_heartbeat(raw(0x703, {0x05, 0x00}), hb), DecodeError::kWrongDlc);
  EXPECT_EQ(decode_heartbeat(raw(0x703, {0x33}), hb), DecodeError::kBadCommand);
  EXPECT_EQ(decode_heartbeat(raw(0x700, {0x05}), hb), DecodeError::kWrongId);
}

TEST(CanopenCodec, EmcyRoundTripAndRejects) {
  Emcy e;
  e.node = 9;
  e.error_code = 0x2310;
  e.error_register = 0x03;
  e.manufacturer = {1, 2, 3, 4, 5};
  const can_frame f = encode_emcy(e);
  EXPECT_EQ(f.can_id, 0x089u);
  EXPECT_EQ(f.data[0], 0x10);
  EXPECT_EQ(f.data[1], 0x23);
  Emcy d;
  ASSERT_EQ(decode_emcy(f, d), DecodeError::kOk);
  EXPECT_EQ(d.node, 9);
  EXPECT_EQ(d.error_code, 0x2310);
  EXPECT_EQ(d.error_register, 0x03);
  EXPECT_EQ(d.manufacturer[4], 5);
  can_frame shortf = f;
  shortf.len = 7;
  EXPECT_EQ(decode_emcy(shortf, d), DecodeError::kWrongDlc);
  EXPECT_EQ(decode_emcy(encode_sync(), d), DecodeError::kWrongId);  // 0x080 is SYNC, not EMCY
}

TEST(CanopenCodec, SdoDownloadRequestAllSizes) {
  for (std::uint8_t size : {std::uint8_t{1}, std::uint8_t{2}, std::uint8_t{4}}) {
    SdoMessage m;
    m.kind = SdoKind::kDownload;
    m.index = 0x6083;
    m.subindex = 0;
    m.size = size;
    m.value = size == 4 ? 0xA1B2C3D4u : (size == 2 ? 0xC3D4u : 0xD4u);
    const can_frame f = encode_sdo_request(4, m);
    EXPECT_EQ(f.can_id, 0x604u);
    EXPECT_EQ(f.len, 8);
    const std::uint8_t expected_cmd = size == 4 ? 0x23 : (size == 2 ? 0x2B : 0x2F);
    EXPECT_EQ(f.data[0], expected_cmd) << int{size};
    std::uint8_t node = 0;
    SdoMessage d;
    ASSERT_EQ(decode_sdo_request(f, node, d), DecodeError::kOk);
    EXPECT_EQ(node, 4);
    EXPECT_EQ(d.kind, SdoKind::kDownload);
    EXPECT_EQ(d.index, 0x6083);
    EXPECT_EQ(d.size, size);
    EXPECT_EQ(d.value, m.value);
  }
}

TEST(CanopenCodec, SdoUploadResponseAndAbort) {
  SdoMessage r;
  r.kind = SdoKind::kUpload;
  r.index = 0x1000;
  r.size = 4;
  r.value = 0x00020192;
  const can_frame f = encode_sdo_response(2, r);
  EXPECT_EQ(f.can_id, 0x582u);
  EXPECT_EQ(f.data[0], 0x43);
  std::uint8_t node = 0;
  SdoMessage d;
  ASSERT_EQ(decode_sdo_response(f, node, d), DecodeError::kOk);
  EXPECT_EQ(d.kind, SdoKind::kUpload);
  EXPECT_EQ(d.value, 0x00020192u);
  EXPECT_EQ(d.size, 4);

  // An abort as a real server sends it: object 0x1234:0 does not exist.
  const can_frame abort = raw(0x582, {0x80, 0x34, 0x12, 0x00, 0x00, 0x00, 0x02, 0x06});
  ASSERT_EQ(decode_sdo_response(abort, node, d), DecodeError::kOk);
  EXPECT_EQ(d.kind, SdoKind::kAbort);
  EXPECT_EQ(d.index, 0x1234);
  EXPECT_EQ(d.abort_code, sdo_abort::kNoObject);
  EXPECT_STREQ(sdo_abort_text(d.abort_code), "object does not exist in the object dictionary");
  EXPECT_STREQ(sdo_abort_text(0x12345678), "unknown abort code");

  SdoMessage ack;
  ack.kind = SdoKind::kDownload;
  ack.index = 0x6040;
  ASSERT_EQ(decode_sdo_response(encode_sdo_response(2, ack), node, d), DecodeError::kOk);
  EXPECT_EQ(d.kind, SdoKind::kDownload);
  EXPECT_EQ(d.index, 0x6040);

  SdoMessage a;
  a.kind = SdoKind::kAbort;
  a.index = 0x6060;
  a.abort_code = sdo_abort::kValueRange;
  ASSERT_EQ(decode_sdo_request(encode_sdo_request(2, a), node, d), DecodeError::kOk);
  EXPECT_EQ(d.kind, SdoKind::kAbort);
  EXPECT_EQ(d.abort_code, sdo_abort::kValueRange);
}

TEST(CanopenCodec, SdoRejectsMalformed) {
  std::uint8_t node = 0;
  SdoMessage d;
  // Unknown command specifiers (ccs 7, 5 on requests; scs 1 on responses).
  EXPECT_EQ(decode_sdo_request(raw(0x601, {0xE0, 0, 0x60, 0, 0, 0, 0, 0}), node, d), DecodeError::kBadCommand);
  EXPECT_EQ(decode_sdo_request(raw(0x601, {0xA0, 0, 0x60, 0, 0, 0, 0, 0}), node, d), DecodeError::kBadCommand);
  EXPECT_EQ(decode_sdo_response(raw(0x581, {0x20, 0, 0x60, 0, 0, 0, 0, 0}), node, d), DecodeError::kBadCommand);
  // Segmented download initiate (e = 0) is not supported.
  EXPECT_EQ(decode_sdo_request(raw(0x601, {0x21, 0, 0x60, 0, 8, 0, 0, 0}), node, d), DecodeError::kBadCommand);
  // n = 1 would mean 3 data bytes: no such object size here.
  EXPECT_EQ(decode_sdo_request(raw(0x601, {0x27, 0, 0x60, 0, 1, 2, 3, 0}), node, d), DecodeError::kBadSize);
  // Reserved bits in an upload request.
  EXPECT_EQ(decode_sdo_request(raw(0x601, {0x41, 0, 0x60, 0, 0, 0, 0, 0}), node, d), DecodeError::kBadCommand);
  // DLC must be 8.
  EXPECT_EQ(decode_sdo_request(raw(0x601, {0x40, 0, 0x60, 0}), node, d), DecodeError::kWrongDlc);
  EXPECT_EQ(decode_sdo_response(raw(0x581, {0x60, 0, 0x60, 0, 0, 0, 0}), node, d), DecodeError::kWrongDlc);
  // A request is not a response and vice versa.
  EXPECT_EQ(decode_sdo_response(raw(0x601, {0x60, 0, 0x60, 0, 0, 0, 0, 0}), node, d), DecodeError::kWrongId);
  EXPECT_EQ(decode_sdo_request(raw(0x581, {0x40, 0, 0x60, 0, 0, 0, 0, 0}), node, d), DecodeError::kWrongId);
  // Size not indicated: 4 data bytes, size 0.
  ASSERT_EQ(decode_sdo_request(raw(0x601, {0x22, 0x83, 0x60, 0, 1, 2, 3, 4}), node, d), DecodeError::kOk);
  EXPECT_EQ(d.size, 0);
  EXPECT_EQ(d.value, 0x04030201u);
}

TEST(CanopenCodec, ClassifyByIdentifier) {
  EXPECT_EQ(classify(raw(0x000, {1, 0})).kind, FrameKind::kNmt);
  EXPECT_EQ(classify(raw(0x080, {})).kind, FrameKind::kSync);
  EXPECT_EQ(classify(raw(0x081, {})).kind, FrameKind::kEmcy);
  EXPECT_EQ(classify(raw(0x081, {})).node, 1);
  EXPECT_EQ(classify(raw(0x1FF, {})).kind, FrameKind::kTpdo1);
  EXPECT_EQ(classify(raw(0x1FF, {})).node, 127);
  EXPECT_EQ(classify(raw(0x180, {})).kind, FrameKind::kOther);  // node 0 is not a node
  EXPECT_EQ(classify(raw(0x282, {})).kind, FrameKind::kTpdo2);
  EXPECT_EQ(classify(raw(0x203, {})).kind, FrameKind::kRpdo1);
  EXPECT_EQ(classify(raw(0x585, {})).kind, FrameKind::kSdoTx);
  EXPECT_EQ(classify(raw(0x605, {})).kind, FrameKind::kSdoRx);
  EXPECT_EQ(classify(raw(0x77F, {})).kind, FrameKind::kHeartbeat);
  EXPECT_EQ(classify(raw(0x7E5, {})).kind, FrameKind::kOther);
  EXPECT_EQ(classify(raw(0x181 | CAN_EFF_FLAG, {})).kind, FrameKind::kOther);
  EXPECT_EQ(classify(raw(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {})).kind, FrameKind::kError);
}

TEST(CanopenCodec, LittleEndianAndSignExtension) {
  std::uint8_t b[4] = {};
  put_le(b, 0x12345678u, 4);
  EXPECT_EQ(b[0], 0x78);
  EXPECT_EQ(b[3], 0x12);
  EXPECT_EQ(get_le(b, 4), 0x12345678u);
  EXPECT_EQ(get_le(b, 2), 0x5678u);
  EXPECT_EQ(sign_extend(0xFFFF, 2), -1);
  EXPECT_EQ(sign_extend(0x8000, 2), -32768);
  EXPECT_EQ(sign_extend(0x7F, 1), 127);
  EXPECT_EQ(sign_extend(0xFF, 1), -1);
  EXPECT_EQ(sign_extend(0xFFFFFFFEu, 4), -2);
}

TEST(CanopenCodec, FrameSinkCountsOverflowWithoutGrowing) {
  FrameSink sink(2);
  EXPECT_TRUE(sink.push(encode_sync()));
  EXPECT_TRUE(sink.push(encode_sync()));
  EXPECT_FALSE(sink.push(encode_sync()));
  EXPECT_EQ(sink.size(), 2u);
  EXPECT_EQ(sink.overflows(), 1u);
  EXPECT_EQ(sink.capacity(), 2u);
  sink.clear();
  EXPECT_TRUE(sink.empty());
}

}  // namespace
}  // namespace carenav::hal::can
