// Strict reading of a node's private parameters: every parameter is read in one place (the
// node's Params::read), a parameter of the wrong type or an unknown private parameter (a typo)
// is an error naming it ("~control_rate: ..."), and the node exits non-zero at start.
#pragma once

#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace lpv_tracker {
namespace ros_layer {

/// Thrown for a bad parameter; what() names it.
class ParamError : public std::invalid_argument {
 public:
  ParamError(const std::string& name, const std::string& why)
      : std::invalid_argument("~" + name + ": " + why) {}
};

class ParamReader {
 public:
  explicit ParamReader(const ros::NodeHandle& pnh) : pnh_(pnh) {}

  /// Reads ~name into value if set (value keeps its default otherwise); wrong type throws.
  template <typename T>
  void get(const std::string& name, T& value, const char* type_name) {
    known_.insert(name);
    if (!pnh_.hasParam(name)) return;
    T v{};
    if (!pnh_.getParam(name, v)) throw ParamError(name, std::string("must be ") + type_name);
    value = v;
  }
  void get(const std::string& name, double& v) { get<double>(name, v, "a number"); }
  void get(const std::string& name, int& v) { get<int>(name, v, "an integer"); }
  void get(const std::string& name, bool& v) { get<bool>(name, v, "a boolean"); }
  void get(const std::string& name, std::string& v) { get<std::string>(name, v, "a string"); }

  /// A string that must be one of `choices`.
  void get_choice(const std::string& name, std::string& v,
                  const std::vector<std::string>& choices) {
    get(name, v);
    if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
      std::string list;
      for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
      throw ParamError(name, "'" + v + "' is not one of " + list);
    }
  }

  /// Throws for a private parameter that no get() asked for (a misspelt name). A nested name
  /// (linear/x/max_velocity) is known when get() asked for it or for its top-level name.
  void reject_unknown() const {
    std::vector<std::string> names;
    if (!ros::param::getParamNames(names)) return;
    const std::string prefix = pnh_.getNamespace() + "/";
    for (const std::string& n : names) {
      if (n.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string rest = n.substr(prefix.size());
      const std::string top = rest.substr(0, rest.find('/'));
      if (!known_.count(top) && !known_.count(rest))
        throw ParamError(rest, "unknown parameter (misspelt?)");
    }
  }

 private:
  ros::NodeHandle pnh_;
  std::set<std::string> known_;
};

inline void require(bool ok, const std::string& name, const std::string& why) {
  if (!ok) throw ParamError(name, why);
}
inline void require_positive(double v, const std::string& name, const std::string& unit) {
  require(std::isfinite(v) && v > 0.0, name, "must be finite and > 0 " + unit);
}

}  // namespace ros_layer
}  // namespace lpv_tracker
