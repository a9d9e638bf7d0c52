#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "carenav/hal/laser/scip_codec.hpp"
#include "carenav/hal/laser/scip_stream.hpp"
#include "scip_test_util.hpp"

namespace carenav::hal::laser {
namespace {

namespace ref = testref;

TEST(ScipCodec, ChecksumOfSpecificationExamples) {
  // Worked by hand: '0'+'0' = 0x60 → 0x20 + 0x30 = 'P'; '9'+'9' = 0x72 → 0x32 + 0x30 = 'b'.
  EXPECT_EQ(scip_checksum("00"), 'P');
  EXPECT_EQ(scip_checksum("99"), 'b');
  // Info lines of the URG-04LX PP reply: the checksum covers the bytes before ';'.
  EXPECT_EQ(scip_checksum("AMIN:44"), '7');
  EXPECT_EQ(scip_checksum("DMIN:20"), '4');
  EXPECT_EQ(scip_checksum("DMAX:5600"), '_');
  EXPECT_EQ(scip_checksum("SCAN:600"), 'e');
  EXPECT_EQ(scip_checksum(""), '0');
  for (const std::string s : {"0Ee", "1Dh", "VEND:Hokuyo", "0123456789abcdefghijklmnopqrstuvwxyz"})
    EXPECT_EQ(scip_checksum(s), ref::checksum(s)) << s;
}

TEST(ScipCodec, DecodesSpecificationExamples) {
  std::uint32_t v = 0;
  // "CB": (0x43 − 0x30) · 64 + (0x42 − 0x30) = 19 · 64 + 18 = 1234.
  ASSERT_TRUE(scip_decode_value("CB", v));
  EXPECT_EQ(v, 1234u);
  // "1Dh": 1 · 4096 + 20 · 64 + 56 = 5432.
  ASSERT_TRUE(scip_decode_value("1Dh", v));
  EXPECT_EQ(v, 5432u);
  // "m2@0" (4-char): 61·64³ + 2·64² + 16·64 + 0 = 15990784 + 8192 + 1024 = 16000000.
  ASSERT_TRUE(scip_decode_value("m2@0", v));
  EXPECT_EQ(v, 16000000u);
  EXPECT_FALSE(scip_decode_value("", v));
  EXPECT_FALSE(scip_decode_value("00000", v));
  EXPECT_FALSE(scip_decode_value("0p", v));  // 'p' = 0x70 is outside 0x30..0x6F
  EXPECT_FALSE(scip_decode_value("/0", v));
}

TEST(ScipCodec, EncodingRoundTripsAllWidths) {
  char buf[4];
  for (int width = 2; width <= 4; ++width) {
    const std::uint32_t limit = 1u << (6 * width);
    for (std::uint32_t value : {0u, 1u, 63u, 64u, 1234u, limit / 3, limit - 1}) {
      if (value >= limit) continue;
      ASSERT_TRUE(scip_encode_value(value, width, buf));
      EXPECT_EQ(std::string(buf, static_cast<std::size_t>(width)), ref::encode(value, width));
      std::uint32_t back = 0;
      ASSERT_TRUE(scip_decode_value(std::string_view(buf, static_cast<std::size_t>(width)), back));
      EXPECT_EQ(back, value);
    }
    EXPECT_FALSE(scip_encode_value(limit, width, buf)) << "width " << width;
  }
  for (std::uint32_t value = 0; value < 4096; ++value) {
    ASSERT_TRUE(scip_encode_value(value, 2, buf));
    std::uint32_t back = 0;
    ASSERT_TRUE(scip_decode_value(std::string_view(buf, 2), back));
    ASSERT_EQ(back, value);
  }
}

TEST(ScipCodec, ParsesAndFormatsScanCommands) {
  ScipScanCommand c;
  ASSERT_TRUE(parse_scan_command("MD0044072501000", c));
  EXPECT_EQ(c.start, 44);
  EXPECT_EQ(c.end, 725);
  EXPECT_EQ(c.cluster, 1);
  EXPECT_EQ(c.interval, 0);
  EXPECT_EQ(c.scans, 0);
  EXPECT_EQ(c.width(), 3);
  EXPECT_EQ(c.beams(), 682);
  EXPECT_EQ(format_scan_command(c), "MD0044072501000");
  ASSERT_TRUE(parse_scan_command("MS0000108003205;tag1", c));
  EXPECT_EQ(c.cluster, 3);
  EXPECT_EQ(c.interval, 2);
  EXPECT_EQ(c.scans, 5);
  EXPECT_EQ(c.tag, "tag1");
  EXPECT_EQ(c.width(), 2);
  EXPECT_EQ(c.beams(), 361);  // ceil(1081 / 3)
  ASSERT_TRUE(parse_scan_command("GD0000108001", c));
  EXPECT_FALSE(c.continuous());
  EXPECT_EQ(format_scan_command(c), "GD0000108001");
  EXPECT_FALSE(parse_scan_command("MD00440725010", c));   // short
  EXPECT_FALSE(parse_scan_command("MD004407250100x", c)); // non-numeric
  EXPECT_FALSE(parse_scan_command("XX0044072501000", c));
}

TEST(ScipCodec, DecodesAHandBuiltMdReply) {
  std::vector<std::uint32_t> src;
  for (std::uint32_t i = 0; i < 100; ++i) src.push_back(20 + i * 997 % 60000);
  // 100 beams × 3 chars = 300 chars → data lines of 64, 64, 64, 64, 44 (values straddle lines).
  const std::string bytes = ref::scan_reply("MD0100019901000", "99", 123456, src, 3);
  std::vector<std::uint32_t> values(200);
  ScipReply r;
  const ScipError e = decode_reply(bytes, values, r);
  ASSERT_TRUE(e.ok()) << e.to_string();
  EXPECT_TRUE(r.is_scan);
  EXPECT_TRUE(r.has_data);
  EXPECT_TRUE(r.status_is('9', '9'));
  EXPECT_EQ(r.timestamp, 123456u);
  ASSERT_EQ(r.value_count, 100u);
  for (std::size_t i = 0; i < src.size(); ++i) EXPECT_EQ(values[i], src[i]) << i;
}

TEST(ScipCodec, EncoderMatchesTheReferenceBuilder) {
  std::vector<std::uint32_t> src(1081);
  for (std::size_t i = 0; i < src.size(); ++i) src[i] = static_cast<std::uint32_t>(i * 37 % 4000);
  for (int width : {2, 3}) {
    std::string out;
    append_scan_reply(out, width == 3 ? "MD0000108001000" : "MS0000108001000", "99", 42, src, width);
    EXPECT_EQ(out, ref::scan_reply(width == 3 ? "MD0000108001000" : "MS0000108001000", "99", 42, src, width));
  }
  std::string s;
  append_status_reply(s, "QT", "00");
  EXPECT_EQ(s, "QT\n00P\n\n");
  s.clear();
  const std::pair<std::string_view, std::string> items[] = {{"AMIN", "44"}, {"SCAN", "600"}};
  append_info_reply(s, "PP", "00", items);
  EXPECT_EQ(s, "PP\n00P\nAMIN:44;7\nSCAN:600;e\n\n");
}

TEST(ScipCodec, GdReplyCarriesDataWithStatus00) {
  const std::vector<std::uint32_t> src = {100, 200, 300};
  const std::string bytes = ref::scan_reply("GD0000000201", "00", 7, src, 3);
  std::vector<std::uint32_t> values(8);
  ScipReply r;
  ASSERT_TRUE(decode_reply(bytes, values, r).ok());
  EXPECT_TRUE(r.has_data);
  EXPECT_EQ(r.value_count, 3u);
  // The MD acknowledgement has status 00 and no data.
  ASSERT_TRUE(decode_reply("MD0000000201000\n00P\n\n", values, r).ok());
  EXPECT_FALSE(r.has_data);
  EXPECT_TRUE(r.status_is('0', '0'));
}

TEST(ScipCodec, ParsesInfoRepliesAndGeometry) {
  const std::string pp = "PP\n00P\n" + ref::line("MODL:URG-04LX").insert(13, ";") + "DMIN:20;4\nDMAX:5600;_\n" +
                         "ARES:1024;\\\nAMIN:44;7\nAMAX:725;o\nAFRT:384;6\nSCAN:600;e\n\n";
  std::vector<std::uint32_t> values(1);
  ScipReply r;
  const ScipError e = decode_reply(pp, values, r);
  ASSERT_TRUE(e.ok()) << e.to_string();
  ScipGeometry g;
  ASSERT_TRUE(parse_geometry(r.info, g));
  EXPECT_EQ(g.dmin_mm, 20);
  EXPECT_EQ(g.dmax_mm, 5600);
  EXPECT_EQ(g.ares, 1024);
  EXPECT_EQ(g.amin, 44);
  EXPECT_EQ(g.amax, 725);
  EXPECT_EQ(g.afrt, 384);
  EXPECT_EQ(g.scan_rpm, 600);
  EXPECT_EQ(g.scan_period(), 100'000'000);
  std::string_view model;
  ASSERT_TRUE(find_info(r.info, "MODL", model));
  EXPECT_EQ(model, "URG-04LX");
}

TEST(ScipCodec, WrongChecksumNamesLineAndCharacters) {
  std::vector<std::uint32_t> src(30, 1000);
  std::string bytes = ref::scan_reply("MD0000002901000", "99", 5, src, 3);
  // Lines: 1 echo, 2 status, 3 timestamp, 4 first data line (64 chars + checksum).
  const std::size_t data4 = bytes.find('\n', bytes.find('\n', bytes.find('\n') + 1) + 1) + 1;
  const std::size_t cs = data4 + 64;
  const char good = bytes[cs];
  bytes[cs] = good == 'A' ? 'B' : 'A';
  std::vector<std::uint32_t> values(64);
  ScipReply r;
  const ScipError e = decode_reply(bytes, values, r);
  ASSERT_TRUE(e.is_checksum());
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.expected, good);
  EXPECT_EQ(e.got, bytes[cs]);
  EXPECT_NE(e.to_string().find("line 4: checksum expected"), std::string::npos) << e.to_string();

  // Status and timestamp checksums.
  EXPECT_EQ(decode_reply("MD0000002901000\n99c\n", values, r).kind, ScipErrorKind::kChecksum);
  EXPECT_EQ(decode_reply("MD0000002901000\n99c\n", values, r).line, 2);
  std::string ts = ref::scan_reply("MD0000000001000", "99", 5, {1000}, 3);
  ts[ts.find("99b\n") + 8] ^= 1;  // the timestamp's checksum character
  EXPECT_EQ(decode_reply(ts, values, r).kind, ScipErrorKind::kChecksum);
  EXPECT_EQ(decode_reply(ts, values, r).line, 3);
  // A corrupted data character (checksum no longer matches).
  std::string d = ref::scan_reply("MD0000000001000", "99", 5, {1000}, 3);
  d[d.size() - 4] = static_cast<char>(d[d.size() - 4] + 1);
  EXPECT_EQ(decode_reply(d, values, r).kind, ScipErrorKind::kChecksum);
}

TEST(ScipCodec, RejectsMalformedReplies) {
  std::vector<std::uint32_t> values(4);
  ScipReply r;
  EXPECT_EQ(decode_reply("", values, r).kind, ScipErrorKind::kEmpty);
  EXPECT_EQ(decode_reply("\n\n", values, r).kind, ScipErrorKind::kEmpty);
  EXPECT_EQ(decode_reply("MD0000000001000", values, r).kind, ScipErrorKind::kUnterminated);
  ASSERT_TRUE(decode_reply("M\n0E" + std::string(1, ref::checksum("0E")) + "\n\n", values, r).ok());  // echo of a 1-char line
  EXPECT_EQ(r.command, "M");
  EXPECT_EQ(decode_reply("MD00000000010x0\n00P\n\n", values, r).kind, ScipErrorKind::kBadEcho);
  // The same echo with an error status is the device rejecting our command: decoded.
  ASSERT_TRUE(decode_reply("MD00000000010x0\n" + ref::line("07") + "\n", values, r).ok());
  EXPECT_TRUE(r.status_is('0', '7'));
  EXPECT_FALSE(r.is_scan);
  EXPECT_EQ(decode_reply("QT\n00\n\n", values, r).kind, ScipErrorKind::kBadStatus);
  EXPECT_EQ(decode_reply("PP\n00P\nAMIN44\n\n", values, r).kind, ScipErrorKind::kBadInfoLine);
  EXPECT_EQ(decode_reply("PP\n00P\nAMIN:44;8\n\n", values, r).kind, ScipErrorKind::kChecksum);
  // Truncated: the data stops before the empty line, or mid-line.
  const std::string full = ref::scan_reply("MD0000000301000", "99", 1, {100, 200, 300, 400}, 3);
  for (std::size_t cut = 1; cut + 1 < full.size(); ++cut) {
    const ScipError e = decode_reply(std::string_view(full).substr(0, cut), values, r);
    EXPECT_FALSE(e.ok()) << "cut " << cut;
  }
  EXPECT_TRUE(decode_reply(full, values, r).ok());
  // Fewer values than the echo asks for, and more than the buffer holds.
  EXPECT_EQ(decode_reply(ref::scan_reply("MD0000000401000", "99", 1, {1, 2, 3, 4}, 3), values, r).kind,
            ScipErrorKind::kCountMismatch);
  std::vector<std::uint32_t> small(2);
  EXPECT_EQ(decode_reply(full, small, r).kind, ScipErrorKind::kTooManyValues);
  // Data ending inside a value: 4 chars for 3-char values.
  EXPECT_EQ(decode_reply("MD0000000001000\n99b\n" + ref::line("0000") + ref::line("0000") + "\n", values, r).kind,
            ScipErrorKind::kPartialValue);
  // A character outside 0x30..0x6F with a matching checksum.
  EXPECT_EQ(decode_reply("MD0000000001000\n99b\n" + ref::line("0000") + ref::line("0~0") + "\n", values, r).kind,
            ScipErrorKind::kBadCharacter);
  // A data line longer than 64 + checksum.
  EXPECT_EQ(decode_reply("MD0000000001000\n99b\n" + ref::line("0000") + ref::line(std::string(66, '0')) + "\n",
                         values, r)
                .kind,
            ScipErrorKind::kBadDataLine);
}

TEST(ScipCodec, ErrorStatusReplyDecodesWithItsMeaning) {
  std::vector<std::uint32_t> values(4);
  ScipReply r;
  const std::string bytes = "MD0000200001000\n" + ref::line("04") + "\n";
  ASSERT_TRUE(decode_reply(bytes, values, r).ok());
  EXPECT_TRUE(r.status_is('0', '4'));
  EXPECT_FALSE(r.has_data);
  EXPECT_STREQ(scip_status_meaning(r.command, '0', '4'), "end step is out of range");
  EXPECT_STREQ(scip_status_meaning("MD", '0', '0'), "command received without error");
  EXPECT_STREQ(scip_status_meaning("MD", '9', '9'), "scan data follows");
  EXPECT_STREQ(scip_status_meaning("XX", '0', 'E'), "undefined command");
  EXPECT_STREQ(scip_status_meaning("MD", '5', '0'), "hardware trouble (laser, motor, ...)");
  EXPECT_STREQ(scip_status_meaning("QT", '0', '4'), "unknown status");
}

TEST(ScipCodec, ConvertsToLaserScanByTheSensorConvention) {
  ScipGeometry g;  // UTM-30LX: ARES 1440, AFRT 540, DMIN 23, DMAX 60000
  ScipScanCommand c;
  ASSERT_TRUE(parse_scan_command("MD0000108001000", c));
  std::vector<std::uint32_t> mm(1081, 1500);
  mm[0] = 0;       // error code → NaN
  mm[1] = 22;      // below DMIN → NaN
  mm[2] = 23;      // DMIN → valid
  mm[3] = 60001;   // above DMAX → +inf
  LaserScan s;
  s.ranges.reserve(1081);
  ASSERT_TRUE(to_laser_scan(g, c, mm, s));
  ASSERT_EQ(s.ranges.size(), 1081u);
  EXPECT_TRUE(std::isnan(s.ranges[0]));
  EXPECT_TRUE(std::isnan(s.ranges[1]));
  EXPECT_FLOAT_EQ(s.ranges[2], 0.023f);
  EXPECT_TRUE(std::isinf(s.ranges[3]));
  EXPECT_FLOAT_EQ(s.ranges[4], 1.5f);
  EXPECT_NEAR(s.angle_min, -0.75 * std::numbers::pi, 1e-6);
  EXPECT_NEAR(s.angle_increment, 2.0 * std::numbers::pi / 1440.0, 1e-9);
  EXPECT_NEAR(s.angle(1080), 0.75 * std::numbers::pi, 1e-5);
  EXPECT_FLOAT_EQ(s.range_min, 0.023f);
  EXPECT_FLOAT_EQ(s.range_max, 60.0f);
  // Cluster of 3: beam k is centred on step 3k + 1.
  ASSERT_TRUE(parse_scan_command("MD0000108003000", c));
  std::vector<std::uint32_t> mm3(361, 1000);
  ASSERT_TRUE(to_laser_scan(g, c, mm3, s));
  EXPECT_NEAR(s.angle_min, (1.0 - 540.0) * 2.0 * std::numbers::pi / 1440.0, 1e-6);
  EXPECT_NEAR(s.angle_increment, 3.0 * 2.0 * std::numbers::pi / 1440.0, 1e-7);
  // Wrong count, or more beams than the preallocated capacity: rejected.
  EXPECT_FALSE(to_laser_scan(g, c, std::span<const std::uint32_t>(mm3.data(), 360), s));
  LaserScan tiny;
  EXPECT_FALSE(to_laser_scan(g, c, mm3, tiny));
}

// ---- stream framing ----

std::vector<std::string> collect(ScipStreamParser& p, const std::vector<std::string_view>& chunks) {
  std::vector<std::string> out;
  for (auto c : chunks) p.feed(c, [&](std::string_view r) { out.emplace_back(r); });
  return out;
}

TEST(ScipStream, SplitsRepliesAtEverySegmentBoundary) {
  const std::string a = "QT\n00P\n\n";
  const std::string b = ref::scan_reply("MD0000004001000", "99", 77, std::vector<std::uint32_t>(41, 4321), 3);
  const std::string c = "PP\n00P\nAMIN:44;7\n\n";
  const std::string all = a + b + c;
  for (std::size_t cut = 0; cut <= all.size(); ++cut) {
    ScipStreamParser p(1024);
    const std::string_view v(all);
    const auto got = collect(p, {v.substr(0, cut), v.substr(cut)});
    ASSERT_EQ(got.size(), 3u) << "cut " << cut;
    EXPECT_EQ(got[0], a);
    EXPECT_EQ(got[1], b);
    EXPECT_EQ(got[2], c);
  }
  ScipStreamParser p(1024);
  std::vector<std::string_view> bytes;
  for (std::size_t i = 0; i < all.size(); ++i) bytes.push_back(std::string_view(all).substr(i, 1));
  EXPECT_EQ(collect(p, bytes), (std::vector<std::string>{a, b, c}));
}

TEST(ScipStream, StrayLinefeedsAndGarbageBetweenReplies) {
  const std::string a = "QT\n00P\n\n";
  ScipStreamParser p(256);
  const auto got = collect(p, {"\n\n\n" + a + "\n" + "#garbage!\n\n" + a});
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], a);
  EXPECT_EQ(got[1], "#garbage!\n\n");  // delivered as a reply, which the decoder rejects
  EXPECT_EQ(got[2], a);
  std::vector<std::uint32_t> values(1);
  ScipReply r;
  EXPECT_FALSE(decode_reply(got[1], values, r).ok());
}

TEST(ScipStream, OversizedReplyIsDroppedAndCounted) {
  ScipStreamParser p(64);
  const std::string big = "MD" + std::string(200, '0') + "\n\n";
  const auto got = collect(p, {big, "QT\n00P\n\n"});
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "QT\n00P\n\n");
  EXPECT_EQ(p.overflows(), 1u);
}

}  // namespace
}  // namespace carenav::hal::laser
