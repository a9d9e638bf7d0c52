#include "carenav/eval/hindsight_cli.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "carenav/eval/cli_parse.hpp"
#include "carenav/eval/scenario.hpp"
#include "carenav/eval/suite.hpp"
#include "carenav/hal/map/map_file.hpp"

namespace carenav::eval {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

struct Job {
  std::size_t scenario = 0, episode = 0;
};

std::string fixed(int digits, double v) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

constexpr HindsightStatus kStatuses[] = {HindsightStatus::Avoidable, HindsightStatus::ReplayFailed,
                                         HindsightStatus::NotFound, HindsightStatus::Budget,
                                         HindsightStatus::NotApplicable};

std::map<HindsightStatus, std::size_t> count(const std::vector<const HindsightEpisode*>& eps) {
  std::map<HindsightStatus, std::size_t> c;
  for (const auto* e : eps) ++c[e->result.status];
  return c;
}

// One table row: n, then the count and share of each status, then the median arrival.
std::string row(const std::string& head, const std::vector<const HindsightEpisode*>& eps) {
  const auto c = count(eps);
  std::ostringstream os;
  os << "| " << head << " | " << eps.size();
  for (HindsightStatus s : kStatuses) {
    const std::size_t k = c.count(s) ? c.at(s) : 0;
    os << " | " << k;
    if (s == HindsightStatus::Avoidable && !eps.empty()) {
      os << " (" << fixed(0, 100.0 * static_cast<double>(k) / static_cast<double>(eps.size())) << " %)";
    }
  }
  std::vector<double> arrival;
  for (const auto* e : eps) {
    if (e->result.status == HindsightStatus::Avoidable) arrival.push_back(e->result.arrival_s);
  }
  os << " | " << (arrival.empty() ? std::string("–") : fixed(1, median(arrival))) << " |\n";
  return os.str();
}

}  // namespace

std::vector<HindsightScenario> run_hindsight(const HindsightOptions& o) {
  Validator v("hindsight");
  o.search.validate(v);
  throw_if_invalid(v, "carenav-eval hindsight");
  if (o.episodes == 0) throw ConfigError("--episodes 0: must be at least 1");
  const PlannerSpec planner = parse_planner(o.planner);
  SuiteOptions suite;
  suite.seed = o.seed;
  suite.data_dir = o.data_dir;
  std::vector<Scenario> scenarios;
  std::vector<HindsightScenario> out;
  for (const auto& file : expand_suite(o.suite)) {
    scenarios.push_back(load_scenario(file));
    HindsightScenario hs;
    hs.name = scenarios.back().name;
    hs.title = scenarios.back().title;
    hs.skipped = skip_reason(scenarios.back(), o.data_dir);
    if (hs.skipped.empty()) {
      try {  // as the suite: a scenario whose episode 0 cannot be built is a usage error
        (void)instantiate(scenarios.back(), suite_episode_spec(suite, 0, &planner));
      } catch (const ConfigError& e) {
        throw ConfigError(file.string() + " (episode 0): " + e.what());
      }
      hs.episodes.resize(o.episodes);
    }
    out.push_back(std::move(hs));
  }
  std::vector<Job> jobs;
  for (std::size_t s = 0; s < out.size(); ++s) {
    for (std::size_t e = 0; e < out[s].episodes.size(); ++e) jobs.push_back({s, e});
  }
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < jobs.size(); i = next++) {
      const Job& j = jobs[i];
      HindsightEpisode& he = out[j.scenario].episodes[j.episode];
      he.episode = j.episode;
      try {
        // A fresh load per episode, as the suite's workers do: yaml-cpp trees that
        // share nodes are not thread-safe.
        const Scenario own = load_scenario(scenarios[j.scenario].file);
        const rt::ControllerConfig cfg = instantiate(own, suite_episode_spec(suite, j.episode, &planner));
        const OccupancyGrid map = hal::load_map_server(cfg.map);
        const PeopleFuture future = record_people_future(cfg, map, o.search.check_period_s);
        he.result = search_hindsight(cfg, map, future, o.search);
      } catch (const ConfigError& e) {  // an episode whose draw is invalid (as the suite's error outcome)
        he.result = {};
        he.result.detail = e.what();
      }
      he.result.commands.clear();
      he.result.path.clear();
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 1; t < std::max(1u, o.jobs); ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  return out;
}

std::string hindsight_json(const HindsightOptions& o, const std::vector<HindsightScenario>& r) {
  Json j;
  j["seed"] = o.seed;
  j["episodes"] = o.episodes;
  j["planner"] = o.planner;
  const HindsightConfig& c = o.search;
  j["search"] = {{"primitive_s", c.primitive_s},     {"check_period_s", c.check_period_s},
                 {"v_step", c.v_step},               {"w_step", c.w_step},
                 {"margin", c.margin},               {"xy_resolution", c.xy_resolution},
                 {"yaw_bins", c.yaw_bins},           {"heuristic_weight", c.heuristic_weight},
                 {"max_expansions", c.max_expansions}, {"retry_heuristic_weight", c.retry_heuristic_weight}};
  Json scs = Json::array();
  for (const auto& s : r) {
    Json js{{"name", s.name}, {"title", s.title}};
    if (!s.skipped.empty()) js["skipped"] = s.skipped;
    Json eps = Json::array();
    for (const auto& e : s.episodes) {
      Json je{{"episode", e.episode}, {"status", to_string(e.result.status)}, {"expansions", e.result.expansions}};
      if (e.result.status == HindsightStatus::Avoidable || e.result.status == HindsightStatus::ReplayFailed) {
        je["arrival_s"] = e.result.arrival_s;
        je["min_gap_m"] = std::isfinite(e.result.min_gap_m) ? Json(e.result.min_gap_m) : Json(nullptr);
      }
      if (!e.result.detail.empty()) je["detail"] = e.result.detail;
      eps.push_back(std::move(je));
    }
    js["episodes"] = std::move(eps);
    scs.push_back(std::move(js));
  }
  j["scenarios"] = std::move(scs);
  return j.dump(1) + "\n";
}

std::string hindsight_markdown(const HindsightOptions& o, const std::vector<HindsightScenario>& r,
                               const std::string& compare_json) {
  std::ostringstream md;
  md << "# carenav-eval hindsight\n\n"
     << "Suite seed " << o.seed << ", episodes 0–" << o.episodes - 1 << " per scenario, limits of `" << o.planner
     << "`; primitives of " << fixed(2, o.search.primitive_s) << " s, margin " << fixed(2, o.search.margin)
     << " m, budget " << o.search.max_expansions << " expansions. `avoidable`: a path found and replayed in the "
     << "simulator to the goal untouched; `not found`: the lattice was exhausted; `budget`: undecided.\n\n";
  const std::string head =
      "| scenario | n | avoidable | replay failed | not found | budget | not applicable | hindsight arrival s, median |\n"
      "|---|--:|--:|--:|--:|--:|--:|--:|\n";
  md << head;
  std::vector<const HindsightEpisode*> all;
  for (const auto& s : r) {
    if (!s.skipped.empty()) {
      md << "| " << s.name << " | skipped: " << s.skipped << " |||||||\n";
      continue;
    }
    std::vector<const HindsightEpisode*> eps;
    for (const auto& e : s.episodes) eps.push_back(&e);
    all.insert(all.end(), eps.begin(), eps.end());
    md << row(s.name, eps);
  }
  md << row("all", all);
  for (const auto& s : r) {
    for (const auto& e : s.episodes) {
      if (e.result.status == HindsightStatus::NotApplicable) {
        md << "\n" << s.name << ": not applicable (" << e.result.detail << ").\n";
        break;
      }
    }
  }
  if (compare_json.empty()) return md.str();

  Json c;
  try {
    c = Json::parse(compare_json);
  } catch (const std::exception& e) {
    throw ConfigError("--compare: not JSON: " + std::string(e.what()));
  }
  if (!c.contains("suite") || !c["suite"].contains("seed") || !c.contains("scenarios")) {
    throw ConfigError("--compare: not a carenav-eval scenarios summary.json (no suite.seed or scenarios)");
  }
  if (c["suite"]["seed"].get<std::uint64_t>() != o.seed) {
    throw ConfigError("--compare: suite seed " + std::to_string(c["suite"]["seed"].get<std::uint64_t>()) +
                      " differs from --seed " + std::to_string(o.seed) + ": the episodes would not be the same");
  }
  // planner → status → [failed outcomes]; episodes both runs have.
  std::map<std::string, std::map<std::string, std::map<HindsightStatus, std::size_t>>> cross;
  std::vector<std::string> planners;
  // Episodes the bound cannot judge that some planner of the run drove to the goal:
  // a success is its own certificate.
  std::size_t not_applicable = 0, solved_by_some = 0;
  for (const auto& cs : c.at("scenarios")) {
    const auto it = std::find_if(r.begin(), r.end(), [&](const auto& s) { return s.name == cs.value("name", ""); });
    if (it == r.end()) continue;
    std::vector<std::uint8_t> solved(it->episodes.size(), 0);
    for (const auto& [pname, p] : cs.at("planners").items()) {
      if (std::find(planners.begin(), planners.end(), pname) == planners.end()) planners.push_back(pname);
      for (const auto& e : p.at("episodes")) {
        const auto ep = e.at("episode").get<std::size_t>();
        if (ep >= it->episodes.size()) continue;
        const std::string outcome = e.at("outcome").get<std::string>();
        ++cross[pname][outcome][it->episodes[ep].result.status];
        if (outcome == "success") solved[ep] = 1;
      }
    }
    for (std::size_t ep = 0; ep < solved.size(); ++ep) {
      if (it->episodes[ep].result.status != HindsightStatus::NotApplicable) continue;
      ++not_applicable;
      solved_by_some += solved[ep];
    }
  }
  md << "\nAgainst `" << o.compare.filename().string() << "` (" << o.compare.string()
     << "), the episodes both cover: each planner's outcomes by the episode's hindsight status.\n\n"
     << "| planner | outcome | episodes | avoidable | replay failed | not found | budget | not applicable |\n"
     << "|---|---|--:|--:|--:|--:|--:|--:|\n";
  for (const auto& pname : planners) {
    for (const auto& [outcome, by] : cross[pname]) {
      std::size_t n = 0;
      for (const auto& [s, k] : by) n += k;
      md << "| " << pname << " | " << outcome << " | " << n;
      for (HindsightStatus s : kStatuses) md << " | " << (by.count(s) ? by.at(s) : 0);
      md << " |\n";
    }
  }
  if (not_applicable > 0) {
    md << "\nOf the " << not_applicable << " episodes the bound cannot judge, " << solved_by_some
       << " were driven to the goal without contact by at least one planner of this run.\n";
  }
  return md.str();
}

std::string hindsight_usage() {
  return "usage: carenav-eval hindsight [options]\n"
         "The hindsight bound: for each episode of the suite whose people ignore the robot, records their\n"
         "paths (robot standing) and searches a space-time path for the robot with the planner's velocity\n"
         "and acceleration limits; a path found is replayed in the simulator. An episode is avoidable when\n"
         "the replay reaches the goal without touching anyone. Writes hindsight.json and hindsight.md.\n"
         "  --suite DIR|FILE...   scenario files or folders of *.yaml (default: config/scenarios)\n"
         "  --planner SPEC        whose configuration gives the limits (default pa)\n"
         "  --episodes N          episodes 0..N-1 per scenario, the suite's draws (default 50)\n"
         "  --seed S              suite seed (default 1)\n"
         "  --jobs N              episodes in parallel threads (default: number of cores)\n"
         "  --out DIR             output folder (default out/hindsight)\n"
         "  --data DIR            data folder (default $CARENAV_DATA_DIR, else ../shared/data)\n"
         "  --compare FILE        a `scenarios` summary.json of the same seed: its outcomes by hindsight status\n"
         "  --margin M            m kept from people and walls in the search (default 0.05)\n"
         "  --primitive S         s per motion primitive (default 0.4)\n"
         "  --max-expansions N    search budget per episode (default 300000)\n"
         "  --heuristic-weight W  weighted A* (default 1.5; 1 = plain A*)\n"
         "  --quiet               no table on stdout\n"
         "  --help                this text\n"
         "Exit status: 0 ran, 2 usage or configuration error, 1 output failure.\n";
}

std::optional<HindsightCommandLine> parse_hindsight_args(const std::vector<std::string>& args,
                                                         const CliDefaults& defaults, std::string& error) {
  HindsightCommandLine c;
  HindsightOptions& o = c.options;
  o.jobs = defaults.jobs;
  o.data_dir = defaults.data_dir;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    std::string v;
    auto value = [&] {
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) {
        error = a + ": needs a value";
        return false;
      }
      v = args[++i];
      return true;
    };
    auto number = [&](auto& out, const char* rule, auto ok) {
      if (!value()) return false;
      if (!parse_number(v, out) || !ok(out)) {
        error = a + " " + v + ": " + rule;
        return false;
      }
      return true;
    };
    if (a == "--help" || a == "-h") {
      c.help = true;
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--suite") {
      if (!value()) return std::nullopt;
      o.suite.emplace_back(v);
      while (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0) o.suite.emplace_back(args[++i]);
    } else if (a == "--planner") {
      if (!value()) return std::nullopt;
      o.planner = v;
    } else if (a == "--out") {
      if (!value()) return std::nullopt;
      o.out = v;
    } else if (a == "--data") {
      if (!value()) return std::nullopt;
      o.data_dir = v;
    } else if (a == "--compare") {
      if (!value()) return std::nullopt;
      o.compare = v;
    } else if (a == "--episodes") {
      if (!number(o.episodes, "must be a positive integer", [](std::size_t n) { return n > 0; })) return std::nullopt;
    } else if (a == "--seed") {
      if (!number(o.seed, "must be a non-negative integer", [](std::uint64_t) { return true; })) return std::nullopt;
    } else if (a == "--jobs") {
      if (!number(o.jobs, "must be a positive integer", [](unsigned n) { return n > 0; })) return std::nullopt;
    } else if (a == "--margin") {
      if (!number(o.search.margin, "must be in [0, 1) m", [](double m) { return m >= 0.0 && m < 1.0; })) {
        return std::nullopt;
      }
    } else if (a == "--primitive") {
      if (!number(o.search.primitive_s, "must be in (0, 2] s", [](double s) { return s > 0.0 && s <= 2.0; })) {
        return std::nullopt;
      }
    } else if (a == "--max-expansions") {
      if (!number(o.search.max_expansions, "must be a positive integer", [](std::size_t n) { return n > 0; })) {
        return std::nullopt;
      }
    } else if (a == "--heuristic-weight") {
      if (!number(o.search.heuristic_weight, "must be >= 1", [](double w) { return w >= 1.0; })) return std::nullopt;
    } else {
      error = "unknown option " + a;
      return std::nullopt;
    }
  }
  if (o.suite.empty()) o.suite.push_back(defaults.suite);
  return c;
}

int run_hindsight_command(const std::vector<std::string>& args, const CliDefaults& defaults, std::ostream& out,
                          std::ostream& err) {
  std::string error;
  const auto cmd = parse_hindsight_args(args, defaults, error);
  if (!cmd) {
    err << "carenav-eval hindsight: " << error << "\n" << hindsight_usage();
    return 2;
  }
  if (cmd->help) {
    out << hindsight_usage();
    return 0;
  }
  const HindsightOptions& o = cmd->options;
  std::string compare;
  std::string md;
  std::vector<HindsightScenario> r;
  try {
    if (!o.compare.empty()) {
      std::ifstream is(o.compare, std::ios::binary);
      if (!is) throw ConfigError("--compare " + o.compare.string() + ": cannot read");
      std::ostringstream text;
      text << is.rdbuf();
      compare = text.str();
    }
    r = run_hindsight(o);
    md = hindsight_markdown(o, r, compare);
  } catch (const ConfigError& e) {
    err << "carenav-eval hindsight: " << e.what() << "\n";
    return 2;
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  for (const auto& [name, text] : {std::pair{"hindsight.json", hindsight_json(o, r)}, std::pair{"hindsight.md", md}}) {
    std::ofstream os(o.out / name, std::ios::binary);
    os << text;
    if (!os) {
      err << "carenav-eval hindsight: cannot write " << (o.out / name).string() << "\n";
      return 1;
    }
  }
  if (!o.quiet) out << md;
  return 0;
}

}  // namespace carenav::eval
