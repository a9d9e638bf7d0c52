#include "yaml_reader.hpp"

#include <map>
#include <sstream>

namespace carenav::rt::detail {

YamlMap::YamlMap(YAML::Node node, std::string path, std::string file)
    : node_(node ? std::move(node) : YAML::Node(YAML::NodeType::Null)), path_(std::move(path)), file_(std::move(file)) {
  if (!node_.IsNull() && !node_.IsMap()) {
    fail_at(node_, "", describe(node_), "must be a mapping of key: value");
  }
  // yaml-cpp keeps every duplicate and lookups return the first, so a second
  // `perception:` section would be silently ignored: reject it here.
  if (node_.IsMap()) {
    std::map<std::string, int> first_line;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) fail_at(kv.first, "", describe(kv.first), "keys must be plain scalars");
      const std::string key = kv.first.Scalar();
      const auto [it, inserted] = first_line.emplace(key, kv.first.Mark().line + 1);
      if (!inserted) fail_at(kv.first, key, key, "duplicate key (first at line " + std::to_string(it->second) + ")");
    }
  }
}

YamlMap YamlMap::child(const std::string& key) {
  seen_.insert(key);
  return YamlMap(at(key), qualify(key), file_);
}

std::vector<YAML::Node> YamlMap::sequence(const std::string& key) {
  seen_.insert(key);
  std::vector<YAML::Node> out;
  const YAML::Node n = at(key);
  if (!n || n.IsNull()) return out;
  if (!n.IsSequence()) fail_at(n, key, describe(n), "must be a list");
  for (const auto& e : n) out.push_back(e);
  return out;
}

YamlMap YamlMap::element(const YAML::Node& n, const std::string& key, std::size_t index) {
  const std::string path = qualify(key) + "[" + std::to_string(index) + "]";
  if (!n.IsMap()) {
    std::ostringstream os;
    os << file_ << ":" << n.Mark().line + 1 << ": " << path << " = " << describe(n) << ": must be a mapping";
    throw ConfigError(os.str());
  }
  return YamlMap(n, path, file_);
}

std::vector<double> YamlMap::numbers(const YAML::Node& n, const std::string& key, std::size_t expected) {
  if (!n.IsSequence()) fail_at(n, key, describe(n), "must be a list of numbers");
  if (expected != 0 && n.size() != expected) {
    fail_at(n, key, describe(n), "must have " + std::to_string(expected) + " numbers");
  }
  std::vector<double> out;
  for (const auto& e : n) out.push_back(scalar<double>(e, key));
  return out;
}

void YamlMap::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (seen_.count(key) == 0) {
      std::string known;
      for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
      fail_at(kv.first, key, key, "unknown key (known here: " + known + ")");
    }
  }
}

void YamlMap::fail(const std::string& key, const std::string& value, const std::string& rule) const {
  const int line = node_.IsMap() ? node_.Mark().line + 1 : 0;
  std::ostringstream os;
  os << file_;
  if (line > 0) os << ":" << line;
  os << ": " << qualify(key) << " = " << value << ": " << rule;
  throw ConfigError(os.str());
}

void YamlMap::fail_at(const YAML::Node& n, const std::string& key, const std::string& value,
                      const std::string& rule) const {
  std::ostringstream os;
  os << file_ << ":" << n.Mark().line + 1 << ": " << (key.empty() ? path_ : qualify(key)) << " = " << value
     << ": " << rule;
  throw ConfigError(os.str());
}

std::string YamlMap::describe(const YAML::Node& n) {
  if (!n || n.IsNull()) return "(null)";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

}  // namespace carenav::rt::detail
