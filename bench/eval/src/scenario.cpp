#include "carenav/eval/scenario.hpp"

#include "carenav/planning/planner_registry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <utility>

#include "carenav/core/validation.hpp"
#include "carenav/rt/config_loader.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;

std::string describe(const YAML::Node& n) {
  if (!n || n.IsNull()) return "(null)";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

[[noreturn]] void fail(const std::string& file, const YAML::Node& n, const std::string& path, const std::string& rule) {
  std::ostringstream os;
  os << file;
  if (n && n.Mark().line >= 0) os << ":" << n.Mark().line + 1;
  os << ": " << (path.empty() ? "(top)" : path) << " = " << describe(n) << ": " << rule;
  throw ConfigError(os.str());
}

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

/// Shortest text that reads back as the same double.
std::string exact(double v) {
  char buf[32];
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

double number(const std::string& file, const YAML::Node& n, const std::string& path) {
  double v = 0.0;
  if (!n.IsScalar()) fail(file, n, path, "must be a number");
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(file, n, path, "must be a number");
  }
  if (!std::isfinite(v)) fail(file, n, path, "must be a finite number");
  return v;
}

/// The two numbers of [a, b].
std::pair<double, double> pair_of(const std::string& file, const YAML::Node& args, const std::string& path,
                                  const std::string& form) {
  if (!args.IsSequence() || args.size() != 2) fail(file, args, path, "must be " + form);
  return {number(file, args[0], path), number(file, args[1], path)};
}

constexpr const char* kRandomisers[] = {"uniform", "uniform_int", "normal", "choice"};

bool is_randomiser_key(const std::string& k) {
  for (const char* r : kRandomisers) {
    if (k == r) return true;
  }
  return false;
}

std::string substitute_data(std::string s, const std::string& data_dir) {
  static constexpr std::string_view kVar = "${data}";
  for (std::size_t at = s.find(kVar); at != std::string::npos; at = s.find(kVar, at + data_dir.size())) {
    s.replace(at, kVar.size(), data_dir);
  }
  return s;
}

/// A new mapping with the same entries (so that adding keys leaves `n` unchanged).
YAML::Node shallow_copy(const YAML::Node& n) {
  YAML::Node out(YAML::NodeType::Map);
  if (n && n.IsMap()) {
    for (const auto& kv : n) out[kv.first] = kv.second;  // the key node keeps its line for messages
  }
  return out;
}

/// Keys whose values are file paths, relative to the file that sets them. The
/// config loader resolves them against one folder; the base and the scenario live
/// in different folders, so each tree's paths are made absolute before merging.
void absolutise_paths(YAML::Node& tree, const fs::path& dir) {
  // yaml-cpp nodes share their data: assigning a Node re-points this tree's entry,
  // assigning a string would rewrite the data that other trees share.
  auto fix = [&](YAML::Node parent, const char* key) {
    const YAML::Node n = parent[key];
    if (n && n.IsScalar() && !n.Scalar().empty() && fs::path(n.Scalar()).is_relative()) {
      parent[key] = YAML::Node((dir / n.Scalar()).lexically_normal().string());
    }
  };
  if (!tree.IsMap()) return;
  fix(tree, "map");
  const YAML::Node people = tree["people"];
  if (people && people.IsMap() && people["replays"] && people["replays"].IsSequence()) {
    YAML::Node replays(YAML::NodeType::Sequence);
    for (const YAML::Node& r : people["replays"]) {
      YAML::Node copy = r.IsMap() ? shallow_copy(r) : r;
      if (copy.IsMap()) fix(copy, "file");
      replays.push_back(copy);
    }
    YAML::Node p = shallow_copy(people);
    p["replays"] = replays;
    tree["people"] = p;
  }
}

/// Sets tree.a.b = value without touching nodes shared with other trees.
/// Sets tree[path[0]][path[1]]... = value, copying each map on the way so that
/// nodes shared with other trees (the scenario's base) are not rewritten.
void set_path(YAML::Node& tree, const std::vector<std::string>& path, std::size_t at, const std::string& value) {
  if (at + 1 == path.size()) {
    tree[path[at]] = YAML::Node(value);
    return;
  }
  YAML::Node child = shallow_copy(tree[path[at]]);
  set_path(child, path, at + 1, value);
  tree[path[at]] = child;
}

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

YAML::Node parse_file(const fs::path& file) {
  if (!fs::exists(file)) throw ConfigError(file.string() + ": file not found");
  try {
    return YAML::LoadFile(file.string());
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file.string() + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file.string() + ": cannot read: " + e.what());
  }
}

}  // namespace

Scenario load_scenario(const fs::path& path) {
  Scenario s;
  s.file = fs::absolute(path).lexically_normal();
  const std::string file = s.file.string();
  const YAML::Node root = parse_file(s.file);
  if (!root.IsMap()) fail(file, root, "", "a scenario file must be a mapping with a `scenario:` header");
  const YAML::Node head = root["scenario"];
  if (!head) fail(file, root, "scenario", "is required (name, title, base, requires)");
  if (!head.IsMap()) fail(file, head, "scenario", "must be a mapping of name, title, base, requires");
  for (const auto& kv : head) {
    const std::string k = kv.first.Scalar();
    if (k != "name" && k != "title" && k != "base" && k != "requires") {
      fail(file, kv.first, "scenario." + k, "unknown key (known here: base, name, requires, title)");
    }
  }
  auto text = [&](const char* key, bool required) {
    const YAML::Node n = head[key];
    if (!n) {
      if (required) fail(file, head, std::string("scenario.") + key, "is required");
      return std::string();
    }
    if (!n.IsScalar()) fail(file, n, std::string("scenario.") + key, "must be a string");
    return n.Scalar();
  };
  s.name = text("name", true);
  if (!valid_name(s.name)) fail(file, head["name"], "scenario.name", "must be non-empty and use only a-z, 0-9 and _");
  s.title = text("title", false);
  const std::string base = text("base", true);
  s.base = (fs::path(base).is_absolute() ? fs::path(base) : s.file.parent_path() / base).lexically_normal();
  if (const YAML::Node req = head["requires"]) {
    if (!req.IsSequence()) fail(file, req, "scenario.requires", "must be a list of files relative to the data folder");
    for (std::size_t i = 0; i < req.size(); ++i) {
      if (!req[i].IsScalar()) fail(file, req[i], "scenario.requires[" + std::to_string(i) + "]", "must be a string");
      s.requires_files.push_back(req[i].Scalar());
    }
  }
  s.base_tree = parse_file(s.base);
  if (!s.base_tree.IsMap()) fail(s.base.string(), s.base_tree, "", "a base configuration must be a mapping");
  absolutise_paths(s.base_tree, s.base.parent_path());
  s.overlay = YAML::Node(YAML::NodeType::Map);
  for (const auto& kv : root) {
    if (kv.first.Scalar() != "scenario") s.overlay[kv.first.Scalar()] = kv.second;
  }
  return s;
}

std::vector<fs::path> missing_requirements(const Scenario& s, const fs::path& data_dir) {
  std::vector<fs::path> out;
  for (const auto& r : s.requires_files) {
    const fs::path p = data_dir / r;
    if (!fs::exists(p)) out.push_back(p);
  }
  return out;
}

namespace {
/// The planning module's registry, as the suite needs it (built once; immutable after).
const std::vector<PlannerSpec>& planners() {
  static const std::vector<PlannerSpec> all = [] {
    std::vector<PlannerSpec> v;
    for (const auto& p : planning::planner_variants()) v.push_back({p.name, p.needs_people, {}});
    return v;
  }();
  return all;
}
}  // namespace

std::span<const PlannerSpec> planner_registry() { return planners(); }

const PlannerSpec* find_planner(std::string_view name) {
  for (const auto& p : planners()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

PlannerSpec parse_planner(std::string_view spec) {
  const std::string text(spec);
  const std::size_t colon = text.find(':');
  const PlannerSpec* base = find_planner(text.substr(0, colon));
  if (base == nullptr) {
    std::string known;
    for (const auto& q : planners()) known += (known.empty() ? "" : ", ") + std::string(q.name);
    throw ConfigError("--planners " + text + ": unknown planner (known: " + known + ")");
  }
  PlannerSpec out = *base;
  for (std::size_t at = colon; at != std::string::npos;) {
    const std::size_t next = text.find(':', at + 1);
    const std::string kv = text.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1);
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == kv.size()) {
      throw ConfigError("--planners " + text + ": option '" + kv + "' must be key=value");
    }
    const std::string key = kv.substr(0, eq);
    if (key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos) {
      throw ConfigError("--planners " + text + ": option '" + kv + "': a dotted key needs a name between dots");
    }
    std::string value = kv.substr(eq + 1);
    if (value == "on") value = "true";
    if (value == "off") value = "false";
    out.options.emplace_back(key, value);
    at = next;
  }
  return out;
}

std::uint64_t episode_seed(std::uint64_t suite_seed, std::string_view scenario, std::size_t episode) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a of the name
  for (const char c : scenario) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return mix(mix(mix(suite_seed) ^ h) ^ static_cast<std::uint64_t>(episode));
}

YAML::Node draw_randomisers(const YAML::Node& node, Rng& rng, const std::string& data_dir, const std::string& file,
                            const std::string& path) {
  if (!node || node.IsNull()) return node;
  if (node.IsScalar()) {
    const std::string v = node.Scalar();
    if (v.find("${data}") == std::string::npos) return node;
    return YAML::Node(substitute_data(v, data_dir));
  }
  if (node.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (std::size_t i = 0; i < node.size(); ++i) {
      out.push_back(draw_randomisers(node[i], rng, data_dir, file, path + "[" + std::to_string(i) + "]"));
    }
    return out;
  }
  // A mapping: a randomiser, or a plain mapping whose values are drawn in order.
  bool any_randomiser = false;
  for (const auto& kv : node) any_randomiser = any_randomiser || is_randomiser_key(kv.first.Scalar());
  if (!any_randomiser) {
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& kv : node) {
      out[kv.first] = draw_randomisers(kv.second, rng, data_dir, file, join(path, kv.first.Scalar()));
    }
    return out;
  }
  if (node.size() != 1) fail(file, node, path, "a randomiser must be the only key of its mapping");
  const auto kv = *node.begin();
  const std::string kind = kv.first.Scalar();
  const YAML::Node args = kv.second;
  const std::string where = join(path, kind);
  if (kind == "uniform") {
    const auto [lo, hi] = pair_of(file, args, where, "[lo, hi] with lo <= hi");
    if (lo > hi) fail(file, args, where, "must be [lo, hi] with lo <= hi");
    return YAML::Node(exact(rng.uniform(lo, hi)));
  }
  if (kind == "uniform_int") {
    const auto [lo, hi] = pair_of(file, args, where, "[lo, hi], integers with lo <= hi");
    if (lo != std::floor(lo) || hi != std::floor(hi) || lo > hi || std::abs(lo) > 1e15 || std::abs(hi) > 1e15) {
      fail(file, args, where, "must be [lo, hi], integers with lo <= hi");
    }
    const double span = hi - lo + 1.0;
    const double v = std::min(hi, lo + std::floor(rng.uniform() * span));
    return YAML::Node(std::to_string(static_cast<long long>(v)));
  }
  if (kind == "normal") {
    const auto [mean, sigma] = pair_of(file, args, where, "[mean, sigma] with sigma >= 0");
    if (sigma < 0.0) fail(file, args, where, "must be [mean, sigma] with sigma >= 0");
    return YAML::Node(exact(rng.normal(mean, sigma)));
  }
  // choice
  if (!args.IsSequence() || args.size() == 0) fail(file, args, where, "must be a non-empty list [a, b, ...]");
  const std::size_t n = args.size();
  const std::size_t i = std::min(n - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)));
  return draw_randomisers(args[i], rng, data_dir, file, where + "[" + std::to_string(i) + "]");
}

YAML::Node merge_overlay(const YAML::Node& base, const YAML::Node& overlay) {
  if (!overlay || !overlay.IsMap() || !base || !base.IsMap()) return overlay ? overlay : base;
  YAML::Node out = shallow_copy(base);
  for (const auto& kv : overlay) {
    const std::string k = kv.first.Scalar();
    const YAML::Node b = base[k];
    const YAML::Node v = (b && b.IsMap() && kv.second.IsMap()) ? merge_overlay(b, kv.second) : kv.second;
    // yaml-cpp compares Node keys by identity: an existing key is addressed by its
    // text; a new one is added with the overlay's key node (its line for messages).
    if (b) out[k] = v;
    else out[kv.first] = v;
  }
  return out;
}

YAML::Node episode_tree(const Scenario& s, const EpisodeSpec& e) {
  const std::uint64_t seed = episode_seed(e.suite_seed, s.name, e.episode);
  Rng rng(seed);
  YAML::Node drawn = draw_randomisers(s.overlay, rng, e.data_dir.string(), s.file.string());
  absolutise_paths(drawn, s.file.parent_path());
  YAML::Node tree = merge_overlay(s.base_tree, drawn);
  // The controller's own streams get a different (but equally derived) seed from
  // the draws, so that the draws and the sensor noise are not the same numbers.
  tree["seed"] = YAML::Node(std::to_string(mix(seed) >> 1));  // 63 bits: readable as a signed integer too
  if (e.planner != nullptr) {
    std::string perception = e.perception;
    if (perception.empty() && e.planner->needs_people) perception = "oracle";
    set_path(tree, {"planner", "variant"}, 0, std::string(e.planner->name));
    // An option key is under planner.collision_probability; a dotted key is a
    // path under planner (dwa.v_min=-0.2 sets planner.dwa.v_min).
    for (const auto& [key, value] : e.planner->options) {
      std::vector<std::string> path = {"planner"};
      if (key.find('.') == std::string::npos) path.emplace_back("collision_probability");
      for (std::size_t at = 0; at <= key.size();) {
        const std::size_t dot = std::min(key.find('.', at), key.size());
        path.push_back(key.substr(at, dot - at));
        at = dot + 1;
      }
      set_path(tree, path, 0, value);
    }
    if (!perception.empty()) set_path(tree, {"perception", "mode"}, 0, perception);
  }
  return tree;
}

rt::ControllerConfig instantiate(const Scenario& s, const EpisodeSpec& e) {
  const YAML::Node tree = episode_tree(s, e);
  return rt::load_controller_config(tree, s.file.parent_path(), s.file.string());
}

}  // namespace carenav::eval
