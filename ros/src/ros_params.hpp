// Strict reading of a node's private parameters: every parameter is read in one place (the
// node's Params::read), a parameter of the wrong type or an unknown private parameter (a typo)
// is an error naming it ("~control_rate: ..."), and the node exits non-zero at start. A renamed
// parameter (e.g. to diff_drive_controller's name) is still accepted under its former name with
// a deprecation WARN naming the new one; both names set is an error naming both.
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
  /// ~name/... belongs to another reader (e.g. a dynamic_reconfigure server): not unknown.
  void owned_elsewhere(const std::string& name) { known_.insert(name); }
  void get(const std::string& name, int& v) { get<int>(name, v, "an integer"); }
  void get(const std::string& name, bool& v) { get<bool>(name, v, "a boolean"); }
  void get(const std::string& name, std::string& v) { get<std::string>(name, v, "a string"); }

  /// A list of exactly n numbers (integers accepted), e.g. a covariance diagonal.
  void get(const std::string& name, std::vector<double>& v, std::size_t n) {
    known_.insert(name);
    XmlRpc::XmlRpcValue x;
    if (!pnh_.getParam(name, x)) return;
    if (x.getType() != XmlRpc::XmlRpcValue::TypeArray)
      throw ParamError(name, "must be a list of " + std::to_string(n) + " numbers");
    if (std::size_t(x.size()) != n)
      throw ParamError(name, "must be a list of " + std::to_string(n) + " numbers, not " +
                                 std::to_string(x.size()));
    std::vector<double> out(n);
    for (int i = 0; i < x.size(); ++i) {
      if (x[i].getType() == XmlRpc::XmlRpcValue::TypeDouble)
        out[i] = static_cast<double>(x[i]);
      else if (x[i].getType() == XmlRpc::XmlRpcValue::TypeInt)
        out[i] = static_cast<int>(x[i]);
      else
        throw ParamError(name, "[" + std::to_string(i) + "] must be a number");
    }
    v = out;
  }

  /// For a parameter renamed from ~old to ~name: marks both known; throws when both are set;
  /// when only ~old is, WARNs naming the new name (`deprecated`; an accepted synonym does not
  /// warn) and returns true: the caller then reads ~old.
  bool uses_former_name(const std::string& old, const std::string& name,
                        bool deprecated = true) {
    known_.insert(old);
    known_.insert(name);
    const bool has_old = pnh_.hasParam(old);
    if (has_old && pnh_.hasParam(name))
      throw ParamError(name, "set together with ~" + old + (deprecated ? ", its former name" : "") +
                                 ": set only ~" + name);
    if (has_old && deprecated)
      ROS_WARN("%s: ~%s is deprecated: use ~%s", ros::this_node::getName().c_str(), old.c_str(),
               name.c_str());
    return has_old;
  }

  /// ~name, or ~old (its former name, see uses_former_name), into value.
  template <typename T>
  void get_renamed(const std::string& name, const std::string& old, T& value,
                   bool deprecated = true) {
    get(uses_former_name(old, name, deprecated) ? old : name, value);
  }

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
