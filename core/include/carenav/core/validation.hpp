#pragma once
// Configuration validation (DESIGN §6, after Ceres' Options::IsValid): every
// struct's validate() reports each broken rule with the field, the value and the
// rule, so the loader can name the YAML key path for the user.
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace carenav {

struct ConfigIssue {
  std::string key;    ///< field name relative to the struct (loader adds the path)
  std::string value;  ///< offending value as text
  std::string rule;   ///< what it must satisfy
};

/// Collects issues; a struct's validate(Validator&) calls check() per rule.
class Validator {
 public:
  explicit Validator(std::string prefix = {}) : prefix_(std::move(prefix)) {}

  template <class T>
  void check(bool ok, const std::string& key, const T& value, const std::string& rule) {
    if (ok) return;
    std::ostringstream os;
    os << value;
    issues_.push_back({qualify(key), os.str(), rule});
  }
  /// Validates a nested struct under key `key`.
  template <class S>
  void nested(const std::string& key, const S& s) {
    Validator sub(qualify(key));
    s.validate(sub);
    for (auto& i : sub.issues_) issues_.push_back(std::move(i));
  }
  /// Validates a struct whose fields the file spells differently (flattened into
  /// this level or renamed): `file_key(field)` gives the file's key for each.
  template <class S, class F>
  void nested_as(const S& s, F&& file_key) {
    Validator sub;
    s.validate(sub);
    for (auto& i : sub.issues_) {
      i.key = qualify(file_key(i.key));
      issues_.push_back(std::move(i));
    }
  }
  const std::vector<ConfigIssue>& issues() const { return issues_; }
  bool ok() const { return issues_.empty(); }
  std::string qualify(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

 private:
  std::string prefix_;
  std::vector<ConfigIssue> issues_;
};

/// Thrown at configuration time only, never inside the loop.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws ConfigError listing every issue, one per line: "<source>: <key> = <value>: <rule>".
void throw_if_invalid(const Validator& v, const std::string& source);

}  // namespace carenav
