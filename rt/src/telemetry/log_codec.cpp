#include "carenav/rt/telemetry/log_codec.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <span>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "carenav/hal/log/foxglove_messages.hpp"

namespace carenav::rt::telemetry {
namespace {

using nlohmann::json;

json num(double d) {
  if (std::isfinite(d)) return d;
  if (std::isnan(d)) return "nan";
  return d > 0 ? "inf" : "-inf";
}

double get_num(const json& j) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  throw std::invalid_argument("not a number: " + j.dump());
}

std::string dump(const json& j) { return j.dump(); }

json tick_json(const TickInfo& t) { return {{"tick", t.tick}, {"tick_time_ns", t.tick_time}}; }
void read_tick(const json& j, TickInfo& t) {
  t.tick = j.at("tick").get<std::uint64_t>();
  t.tick_time = j.at("tick_time_ns").get<TimeNs>();
}

int b64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

std::vector<std::uint8_t> base64_decode(std::string_view s) {
  if (s.size() % 4 != 0) throw std::invalid_argument("base64 length is not a multiple of 4");
  std::vector<std::uint8_t> out;
  out.reserve(s.size() / 4 * 3);
  for (std::size_t i = 0; i < s.size(); i += 4) {
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = s[i + static_cast<std::size_t>(k)];
      if (c == '=' && i + 4 == s.size() && k >= 2) {
        v[k] = 0;
        ++pad;
      } else {
        v[k] = b64_value(c);
        if (v[k] < 0 || pad > 0) throw std::invalid_argument("invalid base64 character");
      }
    }
    const auto n = static_cast<std::uint32_t>((v[0] << 18) | (v[1] << 12) | (v[2] << 6) | v[3]);
    out.push_back(static_cast<std::uint8_t>(n >> 16));
    if (pad < 2) out.push_back(static_cast<std::uint8_t>((n >> 8) & 0xFF));
    if (pad < 1) out.push_back(static_cast<std::uint8_t>(n & 0xFF));
  }
  return out;
}

template <class F>
bool decode(std::string_view text, std::string& error, F&& f) {
  try {
    const json j = json::parse(text);
    f(j);
    return true;
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
}

const char* kStampProps = R"("tick": {"type": "integer", "description": "estimation tick that consumed it"},
    "tick_time_ns": {"type": "integer", "description": "controller time of that tick, ns"},
    "stamp_ns": {"type": "integer", "description": "sample time, ns"},)";

std::string object_schema(const std::string& title, const std::string& description, const std::string& props) {
  return R"({"title": ")" + title + R"(", "description": ")" + description +
         R"(", "$comment": "Doubles: numbers, or the strings nan, inf, -inf", "type": "object", "properties": {)" +
         props + "}}";
}

}  // namespace

const std::string& own_schema(std::string_view name) {
  static const std::map<std::string, std::string, std::less<>> schemas = {
      {"carenav.VelocityCommand",
       object_schema("carenav.VelocityCommand", "The planner's velocity command, base_link",
                     R"("timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
    "stamp_ns": {"type": "integer"}, "cycle": {"type": "integer"},
    "linear": {"type": ["number", "string"], "description": "m/s"},
    "angular": {"type": ["number", "string"], "description": "rad/s"},
    "status": {"type": "string"})")},
      {"carenav.Odometry",
       object_schema("carenav.Odometry", "Measured robot velocity (wheel odometry), base_link",
                     R"("timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
    "linear": {"type": ["number", "string"]}, "angular": {"type": ["number", "string"]})")},
      {"carenav.WheelState",
       object_schema("carenav.WheelState", "Wheel encoder state as the estimation stage consumed it",
                     std::string(kStampProps) + R"(
    "left_position": {"type": ["number", "string"]}, "right_position": {"type": ["number", "string"]},
    "left_velocity": {"type": ["number", "string"]}, "right_velocity": {"type": ["number", "string"]})")},
      {"carenav.LocalisationFix",
       object_schema("carenav.LocalisationFix", "Absolute pose fix as the estimation stage consumed it",
                     std::string(kStampProps) + R"(
    "x": {"type": ["number", "string"]}, "y": {"type": ["number", "string"]}, "yaw": {"type": ["number", "string"]},
    "cov": {"type": "array", "items": {"type": ["number", "string"]}, "description": "3x3 row-major"})")},
      {"carenav.LaserScanInput",
       object_schema("carenav.LaserScanInput", "Laser scan as the estimation stage consumed it, bit-exact",
                     std::string(kStampProps) + R"(
    "seq": {"type": "integer"}, "angle_min": {"type": "number"}, "angle_increment": {"type": "number"},
    "range_min": {"type": "number"}, "range_max": {"type": "number"}, "count": {"type": "integer"},
    "ranges": {"type": "string", "contentEncoding": "base64", "description": "little-endian float32 per beam"})")},
      {"carenav.PeopleInput",
       object_schema("carenav.PeopleInput", "People observation (oracle perception) as the estimation stage consumed it",
                     std::string(kStampProps) + R"(
    "seq": {"type": "integer"},
    "people": {"type": "array", "items": {"type": "object", "properties": {
      "id": {"type": "integer"}, "x": {"type": ["number", "string"]}, "y": {"type": ["number", "string"]},
      "vx": {"type": ["number", "string"]}, "vy": {"type": ["number", "string"]},
      "radius": {"type": ["number", "string"]},
      "cov": {"type": "array", "items": {"type": ["number", "string"]}, "description": "4x4 row-major over x, y, vx, vy"}}}})")},
      {"carenav.Outcome",
       object_schema("carenav.Outcome", "How the run ended",
                     R"("outcome": {"type": "string"}, "time_ns": {"type": "integer"},
    "safe_reason": {"type": "string"}, "safe_time_ns": {"type": "integer"})")},
  };
  const auto it = schemas.find(name);
  if (it == schemas.end()) throw std::invalid_argument("no schema " + std::string(name));
  return it->second;
}

std::string encode_wheel_state(const TickInfo& t, const WheelState& s) {
  json j = tick_json(t);
  j["stamp_ns"] = s.stamp;
  j["left_position"] = num(s.left_position);
  j["right_position"] = num(s.right_position);
  j["left_velocity"] = num(s.left_velocity);
  j["right_velocity"] = num(s.right_velocity);
  return dump(j);
}

std::string encode_fix(const TickInfo& t, const LocalisationFix& f) {
  json j = tick_json(t);
  j["stamp_ns"] = f.stamp;
  j["x"] = num(f.X_map_base.x);
  j["y"] = num(f.X_map_base.y);
  j["yaw"] = num(f.X_map_base.yaw);
  json cov = json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) cov.push_back(num(f.cov(r, c)));
  }
  j["cov"] = std::move(cov);
  return dump(j);
}

std::string encode_scan_input(const TickInfo& t, const LaserScan& s) {
  json j = tick_json(t);
  j["stamp_ns"] = s.stamp;
  j["seq"] = s.seq;
  // float → double is exact, and the shortest round-trip double parses back to it.
  j["angle_min"] = num(static_cast<double>(s.angle_min));
  j["angle_increment"] = num(static_cast<double>(s.angle_increment));
  j["range_min"] = num(static_cast<double>(s.range_min));
  j["range_max"] = num(static_cast<double>(s.range_max));
  j["count"] = s.ranges.size();
  std::vector<std::uint8_t> bytes(s.ranges.size() * 4);
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    std::uint32_t u = 0;
    std::memcpy(&u, &s.ranges[i], 4);
    for (int k = 0; k < 4; ++k) bytes[i * 4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(u >> (8 * k));
  }
  j["ranges"] = hal::foxglove::base64_encode(bytes);
  return dump(j);
}

std::string encode_people_input(const TickInfo& t, const PeopleObservation& o) {
  json j = tick_json(t);
  j["stamp_ns"] = o.stamp;
  j["seq"] = o.seq;
  json people = json::array();
  for (const PersonEstimate& p : o.observed()) {
    json cov = json::array();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) cov.push_back(num(p.cov(r, c)));
    }
    people.push_back({{"id", p.id}, {"x", num(p.p_map.x())}, {"y", num(p.p_map.y())}, {"vx", num(p.v_map.x())},
                      {"vy", num(p.v_map.y())}, {"radius", num(p.radius)}, {"cov", std::move(cov)}});
  }
  j["people"] = std::move(people);
  return dump(j);
}

std::string encode_command(const CommandSample& c) {
  const TimeNs t = std::max<TimeNs>(c.stamp, 0);
  json j = {{"timestamp", {{"sec", t / kNsPerSecond}, {"nsec", t % kNsPerSecond}}},
            {"stamp_ns", c.stamp},
            {"cycle", c.cycle},
            {"linear", num(c.v)},
            {"angular", num(c.w)},
            {"status", c.status}};
  return dump(j);
}

std::string encode_outcome(const OutcomeSample& o) {
  return dump(json{{"outcome", o.outcome}, {"time_ns", o.time}, {"safe_reason", o.safe_reason}, {"safe_time_ns", o.safe_time}});
}

bool decode_wheel_state(std::string_view text, TickInfo& t, WheelState& s, std::string& error) {
  return decode(text, error, [&](const json& j) {
    read_tick(j, t);
    s.stamp = j.at("stamp_ns").get<TimeNs>();
    s.left_position = get_num(j.at("left_position"));
    s.right_position = get_num(j.at("right_position"));
    s.left_velocity = get_num(j.at("left_velocity"));
    s.right_velocity = get_num(j.at("right_velocity"));
  });
}

bool decode_fix(std::string_view text, TickInfo& t, LocalisationFix& f, std::string& error) {
  return decode(text, error, [&](const json& j) {
    read_tick(j, t);
    f.stamp = j.at("stamp_ns").get<TimeNs>();
    f.X_map_base.x = get_num(j.at("x"));
    f.X_map_base.y = get_num(j.at("y"));
    f.X_map_base.yaw = get_num(j.at("yaw"));
    const json& cov = j.at("cov");
    if (!cov.is_array() || cov.size() != 9) throw std::invalid_argument("cov: expected 9 numbers");
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) f.cov(r, c) = get_num(cov.at(static_cast<std::size_t>(r * 3 + c)));
    }
  });
}

bool decode_scan_input(std::string_view text, TickInfo& t, LaserScan& s, std::string& error) {
  return decode(text, error, [&](const json& j) {
    read_tick(j, t);
    s.stamp = j.at("stamp_ns").get<TimeNs>();
    s.seq = j.at("seq").get<std::uint64_t>();
    s.angle_min = static_cast<float>(get_num(j.at("angle_min")));
    s.angle_increment = static_cast<float>(get_num(j.at("angle_increment")));
    s.range_min = static_cast<float>(get_num(j.at("range_min")));
    s.range_max = static_cast<float>(get_num(j.at("range_max")));
    const auto count = j.at("count").get<std::size_t>();
    const auto bytes = base64_decode(j.at("ranges").get_ref<const std::string&>());
    if (bytes.size() != count * 4) throw std::invalid_argument("ranges: " + std::to_string(bytes.size()) +
                                                                " bytes for " + std::to_string(count) + " beams");
    s.ranges.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      std::uint32_t u = 0;
      for (int k = 0; k < 4; ++k) u |= static_cast<std::uint32_t>(bytes[i * 4 + static_cast<std::size_t>(k)]) << (8 * k);
      std::memcpy(&s.ranges[i], &u, 4);
    }
  });
}

bool decode_people_input(std::string_view text, TickInfo& t, PeopleObservation& o, std::string& error) {
  return decode(text, error, [&](const json& j) {
    read_tick(j, t);
    o.stamp = j.at("stamp_ns").get<TimeNs>();
    o.seq = j.at("seq").get<std::uint64_t>();
    const json& people = j.at("people");
    if (!people.is_array()) throw std::invalid_argument("people: expected an array");
    if (o.people.size() < people.size()) o.people.resize(people.size());
    for (std::size_t i = 0; i < people.size(); ++i) {
      const json& q = people[i];
      PersonEstimate& p = o.people[i];
      p.id = q.at("id").get<std::uint32_t>();
      p.p_map = {get_num(q.at("x")), get_num(q.at("y"))};
      p.v_map = {get_num(q.at("vx")), get_num(q.at("vy"))};
      p.radius = get_num(q.at("radius"));
      const json& cov = q.at("cov");
      if (!cov.is_array() || cov.size() != 16) throw std::invalid_argument("people[].cov: expected 16 numbers");
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) p.cov(r, c) = get_num(cov.at(static_cast<std::size_t>(r * 4 + c)));
      }
    }
    o.count = static_cast<std::uint32_t>(people.size());
  });
}

bool decode_command(std::string_view text, CommandSample& c, std::string& error) {
  return decode(text, error, [&](const json& j) {
    c.stamp = j.at("stamp_ns").get<TimeNs>();
    c.cycle = j.at("cycle").get<std::uint64_t>();
    c.v = get_num(j.at("linear"));
    c.w = get_num(j.at("angular"));
    c.status = j.at("status").get<std::string>();
  });
}

bool decode_outcome(std::string_view text, OutcomeSample& o, std::string& error) {
  return decode(text, error, [&](const json& j) {
    o.outcome = j.at("outcome").get<std::string>();
    o.time = j.at("time_ns").get<TimeNs>();
    o.safe_reason = j.at("safe_reason").get<std::string>();
    o.safe_time = j.at("safe_time_ns").get<TimeNs>();
  });
}

}  // namespace carenav::rt::telemetry
