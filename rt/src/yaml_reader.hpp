#pragma once
// Strict YAML mapping reader: every key must be read or it is reported as unknown;
// every error names the file, line, key path, value and rule.
#include <cmath>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "carenav/core/validation.hpp"

namespace carenav::rt::detail {

class YamlMap {
 public:
  YamlMap(YAML::Node node, std::string path, std::string file);
  YamlMap(const YamlMap&) = delete;
  YamlMap& operator=(const YamlMap&) = delete;
  ~YamlMap() = default;

  bool has(const std::string& key) const { return static_cast<bool>(at(key)); }
  bool is_sequence(const std::string& key) const { return has(key) && at(key).IsSequence(); }

  /// Reads an optional scalar; the default stays when the key is absent.
  template <class T>
  void get(const std::string& key, T& out) {
    seen_.insert(key);
    const YAML::Node n = at(key);
    if (!n || n.IsNull()) return;
    out = scalar<T>(n, key);
  }
  /// Reads a required scalar.
  template <class T>
  void require(const std::string& key, T& out) {
    if (!has(key)) fail(key, "(missing)", "is required");
    get(key, out);
  }
  /// A nested mapping; absent → an empty mapping (all defaults).
  YamlMap child(const std::string& key);
  /// The raw node under `key` (marked read), for readers that take a YAML::Node.
  YAML::Node raw(const std::string& key) {
    seen_.insert(key);
    return at(key);
  }
  /// A sequence of nodes (absent → empty).
  std::vector<YAML::Node> sequence(const std::string& key);
  /// Wraps a sequence element that must be a mapping.
  YamlMap element(const YAML::Node& n, const std::string& key, std::size_t index);
  /// Reads [a, b, ...] of numbers of a fixed or any length (expected = 0 → any).
  std::vector<double> numbers(const YAML::Node& n, const std::string& key, std::size_t expected);
  /// Throws for the first key that was never read.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& value, const std::string& rule) const;
  [[noreturn]] void fail_at(const YAML::Node& n, const std::string& key, const std::string& value,
                            const std::string& rule) const;
  std::string qualify(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& file() const { return file_; }

  template <class T>
  T scalar(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail_at(n, key, describe(n), std::string("must be ") + type_name<T>());
    const std::string text = n.Scalar();
    if constexpr (std::is_same_v<T, bool>) {
      if (text == "true") return true;
      if (text == "false") return false;
      fail_at(n, key, text, "must be true or false");
    } else if constexpr (std::is_same_v<T, std::string>) {
      return text;
    } else {
      T value{};
      try {
        value = n.as<T>();
      } catch (const YAML::Exception&) {
        fail_at(n, key, text, std::string("must be ") + type_name<T>());
      }
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(value)) fail_at(n, key, text, "must be a finite number");
      }
      return value;
    }
  }

 private:
  /// Const access: yaml-cpp's non-const operator[] would insert the key.
  YAML::Node at(const std::string& key) const {
    const YAML::Node& c = node_;
    if (!c.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    return c[key];
  }
  template <class T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>) return "true or false";
    else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) return "a non-negative integer";
    else if constexpr (std::is_integral_v<T>) return "an integer";
    else if constexpr (std::is_floating_point_v<T>) return "a number";
    else return "a string";
  }
  static std::string describe(const YAML::Node& n);

  YAML::Node node_;
  std::string path_;
  std::string file_;
  std::set<std::string> seen_;
};

}  // namespace carenav::rt::detail
