#include "carenav/rt/replay.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "carenav/hal/log/mcap_reader.hpp"
#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"
#include "carenav/rt/stages/estimation_stage.hpp"
#include "carenav/rt/stages/planner_stage.hpp"
#include "carenav/rt/wiring.hpp"

namespace carenav::rt {
namespace {

using telemetry::CommandSample;
using telemetry::TickInfo;

/// One recorded estimation input, decoded.
struct ReplayInput {
  TickInfo tick;
  std::size_t type = 0;  ///< index into kInputTypes
  WheelState wheel;
  LocalisationFix fix;
  LaserScan scan;
  PeopleObservation people;
};

/// The estimation inputs replay knows: a new input channel (e.g. people
/// observations) is one more entry here, with its topic, decoder and queue.
struct InputType {
  std::string_view topic;
  bool (*decode)(std::string_view json, ReplayInput& in, std::string& error);
  /// Pushes into the wiring; false if the queue dropped something.
  bool (*push)(Wiring& w, const ReplayInput& in);
  std::uint64_t ReplayResult::*counter;
};

const InputType kInputTypes[] = {
    {telemetry::kTopicWheelState,
     [](std::string_view j, ReplayInput& in, std::string& e) { return telemetry::decode_wheel_state(j, in.tick, in.wheel, e); },
     [](Wiring& w, const ReplayInput& in) { return w.wheel_states.push(in.wheel); }, &ReplayResult::wheel_states},
    {telemetry::kTopicFix,
     [](std::string_view j, ReplayInput& in, std::string& e) { return telemetry::decode_fix(j, in.tick, in.fix, e); },
     [](Wiring& w, const ReplayInput& in) { return w.fixes.push(in.fix); }, &ReplayResult::fixes},
    {telemetry::kTopicScanInput,
     [](std::string_view j, ReplayInput& in, std::string& e) { return telemetry::decode_scan_input(j, in.tick, in.scan, e); },
     [](Wiring& w, const ReplayInput& in) { return w.scans.push(in.scan); }, &ReplayResult::scans},
    {telemetry::kTopicPeopleInput,
     [](std::string_view j, ReplayInput& in, std::string& e) { return telemetry::decode_people_input(j, in.tick, in.people, e); },
     [](Wiring& w, const ReplayInput& in) { return w.people.push(in.people); }, &ReplayResult::people},
};

std::string_view text_of(std::span<const std::byte> d) { return {reinterpret_cast<const char*>(d.data()), d.size()}; }

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same(const CommandSample& a, const CommandSample& b) {
  return a.stamp == b.stamp && a.cycle == b.cycle && same_bits(a.v, b.v) && same_bits(a.w, b.w) && a.status == b.status;
}

std::string describe(const CommandSample& c) {
  std::ostringstream os;
  os.precision(17);
  os << "cycle " << c.cycle << " v=" << c.v << " w=" << c.w << " " << c.status;
  return os.str();
}

bool is_external(const std::string& outcome) {
  return outcome == "timeout" || outcome == "collision" || outcome == "safe_stop" || outcome == "stopped" ||
         outcome == "patrol_done";
}

Outcome outcome_of(const std::string& s) {
  for (int i = 0; i <= static_cast<int>(Outcome::Stopped); ++i) {
    if (s == to_string(static_cast<Outcome>(i))) return static_cast<Outcome>(i);
  }
  return Outcome::Stopped;
}

SafeReason reason_of(const std::string& s) {
  for (int i = 0; i < 32; ++i) {
    const auto r = static_cast<SafeReason>(i);
    if (s == to_string(r)) return r;
  }
  return SafeReason::kDeviceStale;
}

/// The recorded configuration, loaded from a temporary copy next to the original
/// file so that its relative paths (map, people files) resolve as they did.
ControllerConfig recorded_config(const std::map<std::string, std::string>& meta, const std::filesystem::path& log) {
  const auto yaml = meta.find("yaml");
  const auto file = meta.find("config_file");
  if (yaml == meta.end() || file == meta.end() || yaml->second.empty()) {
    throw ConfigError(log.string() + ": the log holds no configuration (no " + std::string(telemetry::kConfigMetadata) +
                      " metadata); pass --config FILE");
  }
  const std::filesystem::path original = file->second;
  const std::filesystem::path dir = original.parent_path();
  if (!std::filesystem::is_directory(dir)) {
    throw ConfigError(log.string() + ": the recorded configuration " + original.string() +
                      " resolves its paths in " + dir.string() + ", which does not exist here; pass --config FILE");
  }
  const std::filesystem::path tmp =
      dir / ("." + original.stem().string() + ".replay-" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << yaml->second;
    if (!out) throw ConfigError(tmp.string() + ": cannot write the recorded configuration; pass --config FILE");
  }
  struct Remove {
    std::filesystem::path p;
    ~Remove() {
      std::error_code ec;
      std::filesystem::remove(p, ec);
    }
  } remove{tmp};
  ControllerConfig cfg = load_controller_config(tmp);
  cfg.source = original;
  return cfg;
}

}  // namespace

std::string ReplayResult::text(const std::filesystem::path& log) const {
  std::ostringstream os;
  const std::string name = log.string();
  if (damaged) {
    os << "replay: " << name << ": damaged at byte offset " << damage_offset << ": " << damage
       << "; replaying the part before it\n";
  }
  if (!notes.empty()) os << notes;
  os << "replay: " << name << ": " << input_ticks << " estimation ticks (" << wheel_states << " wheel states, " << fixes
     << " fixes, " << scans << " scans), configuration " << config_source << "\n";
  os << "replay: " << recorded_commands << " commands";
  if (identical) {
    os << ", identical\n";
  } else {
    os << " recorded, " << replayed_commands << " replayed; first mismatch at command " << first_mismatch;
    if (recorded_at_mismatch) os << " (t = " << to_seconds(recorded_at_mismatch->stamp) << " s)";
    else if (replayed_at_mismatch) os << " (t = " << to_seconds(replayed_at_mismatch->stamp) << " s)";
    os << ": recorded " << (recorded_at_mismatch ? describe(*recorded_at_mismatch) : std::string("(none)"))
       << " vs replayed " << (replayed_at_mismatch ? describe(*replayed_at_mismatch) : std::string("(none)"));
    os << (changed_config ? " (expected: the configuration was changed)\n" : "\n");
  }
  return os.str();
}

int ReplayResult::exit_code() const {
  if (damaged) return 1;
  return identical || changed_config ? 0 : 1;
}

ReplayResult replay_log(const ReplayOptions& options) {
  ReplayResult res;
  if (!std::filesystem::exists(options.log)) throw std::runtime_error(options.log.string() + ": file not found");

  // Read everything first: the damage offset is known only at the end.
  struct Raw {
    std::size_t type;  // kInputTypes index, or special values below
    std::string data;
    std::uint64_t offset;
  };
  constexpr std::size_t kCommand = 1000, kOutcome = 1001;
  std::vector<Raw> raw;
  hal::McapReader reader;
  const auto& report = reader.read(options.log, [&](const hal::McapMessageView& m) {
    const std::string_view topic = m.channel->topic;
    std::size_t type = 0;
    if (topic == telemetry::kTopicCmdVel) type = kCommand;
    else if (topic == telemetry::kTopicOutcome) type = kOutcome;
    else {
      type = std::size(kInputTypes);
      for (std::size_t i = 0; i < std::size(kInputTypes); ++i) {
        if (topic == kInputTypes[i].topic) type = i;
      }
      if (type == std::size(kInputTypes)) return;  // not a replay input
    }
    raw.push_back({type, std::string(text_of(m.data)), m.record_offset});
  });
  if (report.file_size == 0 && report.issues.empty()) throw std::runtime_error(options.log.string() + ": empty file");
  if (!report.issues.empty() || !report.complete) {
    res.damaged = true;
    res.damage_offset = report.valid_end;
    res.damage = "file incomplete";
    std::uint64_t first = ~std::uint64_t{0};
    for (const auto& i : report.issues) {
      if (i.offset < first) {
        first = i.offset;
        res.damage = i.what;
      }
    }
    if (first != ~std::uint64_t{0}) res.damage_offset = first;
    // Only what lies before the first damage: after a skipped chunk the inputs have a hole.
    std::erase_if(raw, [&](const Raw& r) { return r.offset >= res.damage_offset; });
  }

  // Configuration: --config, else the recorded one; then the recorded seed and duration.
  std::map<std::string, std::string> meta;
  for (const auto& m : reader.metadata()) {
    if (m.name == telemetry::kConfigMetadata) meta = m.values;
  }
  ControllerConfig cfg;
  if (!options.config.empty()) {
    cfg = load_controller_config(options.config);
    res.config_source = options.config.string();
    res.changed_config = true;
  } else {
    cfg = recorded_config(meta, options.log);
    res.config_source = "recorded in the log (" + cfg.source.string() + ")";
  }
  if (const auto s = meta.find("seed"); s != meta.end() && options.config.empty()) cfg.seed = std::stoull(s->second);
  if (const auto d = meta.find("duration_s"); d != meta.end() && options.config.empty()) cfg.duration_s = std::stod(d->second);
  if (options.seed) cfg.seed = *options.seed;
  if (options.duration_s) cfg.duration_s = *options.duration_s;

  // Decode.
  std::vector<ReplayInput> inputs;
  std::vector<CommandSample> recorded;
  std::optional<telemetry::OutcomeSample> outcome;
  std::ostringstream notes;
  for (const auto& r : raw) {
    std::string error;
    bool ok = true;
    if (r.type == kCommand) {
      CommandSample c;
      ok = telemetry::decode_command(r.data, c, error);
      if (ok) recorded.push_back(std::move(c));
    } else if (r.type == kOutcome) {
      telemetry::OutcomeSample o;
      ok = telemetry::decode_outcome(r.data, o, error);
      if (ok) outcome = o;
    } else {
      ReplayInput in;
      in.type = r.type;
      ok = kInputTypes[r.type].decode(r.data, in, error);
      if (ok) inputs.push_back(std::move(in));
    }
    if (!ok) {
      if (res.bad_messages++ < 5) notes << "replay: message at offset " << r.offset << " skipped: " << error << "\n";
    }
  }
  if (res.bad_messages > 5) notes << "replay: " << res.bad_messages << " messages skipped in all\n";
  // Ticks in recorded order (stable: the order the stage consumed them within a tick).
  std::stable_sort(inputs.begin(), inputs.end(),
                   [](const ReplayInput& a, const ReplayInput& b) { return a.tick.tick < b.tick.tick; });
  res.recorded_commands = recorded.size();

  Controller controller(cfg);
  ReplayParts parts = controller.replay_parts();
  std::vector<CommandSample> replayed;
  replayed.reserve(recorded.size());
  const TimeNs last = recorded.empty() ? -1 : recorded.back().stamp;
  const bool external_end = outcome && is_external(outcome->outcome);
  const bool latch = outcome && !outcome->safe_reason.empty() && outcome->safe_time >= 0;
  bool latched = false, finished = false;
  auto apply_ends = [&](TimeNs t, bool strictly_before) {
    if (latch && !latched && (strictly_before ? outcome->safe_time < t : outcome->safe_time <= t)) {
      parts.wiring.safety.latch(reason_of(outcome->safe_reason), "replayed from the log", outcome->safe_time);
      latched = true;
    }
    if (external_end && !finished && (strictly_before ? outcome->time < t : outcome->time <= t)) {
      parts.planner.finish(outcome_of(outcome->outcome), outcome->time);
      finished = true;
    }
  };
  std::size_t next = 0;
  for (TimeNs tp = 0; tp <= last; tp += parts.planner_period) {
    // Estimation ticks at or before this instant run first (stage order per instant).
    while (next < inputs.size() && inputs[next].tick.tick_time <= tp) {
      const std::uint64_t tick = inputs[next].tick.tick;
      const TimeNs t = inputs[next].tick.tick_time;
      apply_ends(t, true);
      parts.clock.advance_to(t);
      for (; next < inputs.size() && inputs[next].tick.tick == tick; ++next) {
        const auto& type = kInputTypes[inputs[next].type];
        if (!type.push(parts.wiring, inputs[next])) ++res.queue_overflows;
        ++(res.*type.counter);
      }
      parts.estimation.tick(t);
      ++res.input_ticks;
      if (t < tp) apply_ends(t, false);  // at tp the instant goes on with the planner
    }
    apply_ends(tp, true);
    parts.clock.advance_to(tp);
    parts.planner.tick(tp);
    const VelocityCommand& c = parts.planner.last_command();
    replayed.push_back({c.stamp, c.cycle, c.twist.v, c.twist.w, planning::to_string(parts.planner.last_status())});
    apply_ends(tp, false);
  }
  if (res.queue_overflows > 0) {
    notes << "replay: " << res.queue_overflows << " inputs did not fit the controller's queues in their tick\n";
  }
  res.notes = notes.str();
  res.replayed_commands = replayed.size();
  const std::size_t n = std::min(recorded.size(), replayed.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!same(recorded[i], replayed[i])) {
      res.first_mismatch = static_cast<std::int64_t>(i);
      res.recorded_at_mismatch = recorded[i];
      res.replayed_at_mismatch = replayed[i];
      break;
    }
  }
  if (res.first_mismatch < 0 && recorded.size() != replayed.size()) {
    res.first_mismatch = static_cast<std::int64_t>(n);
    if (n < recorded.size()) res.recorded_at_mismatch = recorded[n];
    if (n < replayed.size()) res.replayed_at_mismatch = replayed[n];
  }
  res.identical = res.first_mismatch < 0 && !recorded.empty();
  if (recorded.empty()) res.first_mismatch = 0;
  return res;
}

}  // namespace carenav::rt
