// Private helper of the robot and scenario loaders: strict access to a yaml-cpp tree. Every
// failure throws ConfigError(file, key path, reason) with the YAML line where known.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <set>
#include <string>

#include "lpv_tracker/io/bounded_file.hpp"
#include "lpv_tracker/io/config_error.hpp"
#include "lpv_tracker/io/file_limits.hpp"

namespace lpv_tracker {
namespace io {
namespace detail {

inline std::string join_key(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

inline std::string index_key(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

class StrictReader {
 public:
  explicit StrictReader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const noexcept { return file_; }

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw ConfigError(file_, key, why);
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key,
                         const std::string& why) const {
    const YAML::Mark m = n.Mark();
    if (m.line >= 0)
      throw ConfigError(file_, key, why + " (line " + std::to_string(m.line + 1) + ")");
    throw ConfigError(file_, key, why);
  }

  /// Parses the file (a regular file of at most kMaxConfigFileBytes); the root must be a
  /// mapping.
  YAML::Node load_root() const {
    std::string text;
    try {
      text = read_bounded_file(file_, kMaxConfigFileBytes);
    } catch (const FileRefused& e) {
      fail("", e.what());
    }
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      fail("", std::string("YAML syntax error: ") + e.what());
    }
    if (!root.IsMap()) fail("", "the top level must be a mapping of keys");
    return root;
  }

  void expect_map(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) fail(n, key, "must be a mapping of keys");
  }

  /// Every key of `map` must be in required or optional; every required key must be present;
  /// no key twice.
  void check_keys(const YAML::Node& map, const std::string& path,
                  std::initializer_list<const char*> required,
                  std::initializer_list<const char*> optional = {}) const {
    expect_map(map, path.empty() ? std::string("(top level)") : path);
    std::set<std::string> allowed;
    for (const char* k : required) allowed.insert(k);
    for (const char* k : optional) allowed.insert(k);
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, path, "keys must be plain strings");
      const std::string k = kv.first.Scalar();
      if (!seen.insert(k).second) fail(kv.first, join_key(path, k), "duplicate key");
      if (allowed.count(k) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(kv.first, join_key(path, k), "unknown key (allowed here: " + list + ")");
      }
    }
    for (const char* k : required)
      if (seen.count(k) == 0) fail(map, join_key(path, k), "missing required key");
  }

  static bool has(const YAML::Node& map, const char* key) { return static_cast<bool>(map[key]); }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar() || n.Tag() == "!") fail(n, key, "must be a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, key, "must be a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, key, "must be a finite number, got '" + n.Scalar() + "'");
    return v;
  }
  double positive(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!(v > 0.0)) fail(n, key, "must be > 0, got " + n.Scalar());
    return v;
  }
  double non_negative(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (v < 0.0) fail(n, key, "must be >= 0, got " + n.Scalar());
    return v;
  }

  /// A number in the closed interval r (io/file_limits.hpp); `why` is appended to the message.
  double in_range(const YAML::Node& n, const std::string& key, const limits::Range& r,
                  const std::string& why = "") const {
    const double v = number(n, key);
    if (!(v >= r.lo && v <= r.hi)) fail(n, key, range_message(r, why) + ", got " + n.Scalar());
    return v;
  }
  static std::string range_message(const limits::Range& r, const std::string& why = "") {
    return "must be in [" + format_bound(r.lo) + ", " + format_bound(r.hi) + "] " + r.unit +
           (why.empty() ? "" : " (" + why + ")");
  }
  static std::string format_bound(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }
  /// At most `max` entries in the list n.
  void max_entries(const YAML::Node& n, const std::string& key, double max) const {
    if (static_cast<double>(n.size()) > max)
      fail(n, key, "at most " + format_bound(max) + " entries, got " + std::to_string(n.size()));
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector_in_range(const YAML::Node& n, const std::string& key,
                                              const limits::Range& r,
                                              const std::string& why = "") const {
    const Eigen::Matrix<double, N, 1> v = vector<N>(n, key);
    for (int i = 0; i < N; ++i)
      if (!(v[i] >= r.lo && v[i] <= r.hi))
        fail(n[i], index_key(key, static_cast<std::size_t>(i)),
             range_message(r, why) + ", got " + n[i].Scalar());
    return v;
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != static_cast<std::size_t>(N))
      fail(n, key, "must be a list of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(n[i], index_key(key, static_cast<std::size_t>(i)));
    return v;
  }

  std::string string(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar() || n.Scalar().empty()) fail(n, key, "must be a non-empty string");
    return n.Scalar();
  }

  std::uint64_t unsigned_integer(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar() || n.Tag() == "!") fail(n, key, "must be a non-negative integer");
    const std::string s = n.Scalar();
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
      fail(n, key, "must be a non-negative integer, got '" + s + "'");
    try {
      return n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      fail(n, key, "must be a non-negative integer that fits 64 bits, got '" + s + "'");
    }
  }

  void expect_sequence(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(n, key, "must be a list");
  }

 private:
  std::string file_;
};

/// "Struct.field.sub: why" from a validate() message -> (field.sub, why).
inline std::pair<std::string, std::string> split_validate_message(const std::string& msg,
                                                                  const std::string& prefix) {
  if (msg.rfind(prefix, 0) != 0) return {"", msg};
  const std::size_t colon = msg.find(": ", prefix.size());
  if (colon == std::string::npos) return {"", msg};
  return {msg.substr(prefix.size(), colon - prefix.size()), msg.substr(colon + 2)};
}

}  // namespace detail
}  // namespace io
}  // namespace lpv_tracker
