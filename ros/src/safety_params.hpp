// The controller node's parameters of the command limits, the plausibility gate, the end of the
// reference and the clock tolerance (docs/ros.md), read into the core's CommandSafetyConfig.
// The limits are named and defaulted as ROS diff_drive_controller's: ~linear/x/... and
// ~angular/z/..., every limit off unless has_*_limits is true; min_velocity defaults to
// -max_velocity and min_acceleration to -max_acceleration.
#pragma once

#include <cmath>
#include <string>

#include "lpv_tracker/command_limiter.hpp"
#include "lpv_tracker/node/command_safety.hpp"
#include "ros_params.hpp"

namespace lpv_tracker {
namespace ros_layer {

struct AxisLimitParams {
  AxisLimits<double> limits{};

  /// Reads ~<prefix>/has_velocity_limits, min/max_velocity, has_acceleration_limits,
  /// min/max_acceleration, has_jerk_limits, max_jerk.
  void read(ParamReader& r, const std::string& prefix) {
    double min_v = NAN, min_a = NAN;
    r.get(prefix + "/has_velocity_limits", limits.has_velocity_limits);
    r.get(prefix + "/max_velocity", limits.max_velocity);
    r.get(prefix + "/min_velocity", min_v);
    r.get(prefix + "/has_acceleration_limits", limits.has_acceleration_limits);
    r.get(prefix + "/max_acceleration", limits.max_acceleration);
    r.get(prefix + "/min_acceleration", min_a);
    r.get(prefix + "/has_jerk_limits", limits.has_jerk_limits);
    r.get(prefix + "/max_jerk", limits.max_jerk);
    limits.min_velocity = std::isnan(min_v) ? -limits.max_velocity : min_v;
    limits.min_acceleration = std::isnan(min_a) ? -limits.max_acceleration : min_a;
    try {
      limits.validate(prefix);
    } catch (const std::invalid_argument& e) {  // "linear/x.max_velocity: why"
      const std::string what = e.what();
      const std::size_t dot = what.find('.'), colon = what.find(": ");
      throw ParamError(prefix + "/" + what.substr(dot + 1, colon - dot - 1),
                       what.substr(colon + 2));
    }
  }
};

struct SafetyParams {
  AxisLimitParams linear, angular;
  double max_tracking_error = 0.0;  ///< [m], 0 = off
  double max_heading_error = 0.0;   ///< [rad], 0 = off
  double odom_jump_factor = 2.0;    ///< 0 = no pose-jump gate
  double odom_jump_distance = 0.1;  ///< [m]
  double odom_jump_angle = 0.2;     ///< [rad]
  std::string on_reference_end = "stop";  ///< stop | hold
  double end_stop_duration = 0.5;         ///< [s]
  double clock_tolerance = 0.5;           ///< [s]

  void read(ParamReader& r) {
    linear.read(r, "linear/x");
    angular.read(r, "angular/z");
    r.get("max_tracking_error", max_tracking_error);
    r.get("max_heading_error", max_heading_error);
    r.get("odom_jump_factor", odom_jump_factor);
    r.get("odom_jump_distance", odom_jump_distance);
    r.get("odom_jump_angle", odom_jump_angle);
    r.get_choice("on_reference_end", on_reference_end, {"stop", "hold"});
    r.get("end_stop_duration", end_stop_duration);
    r.get("clock_tolerance", clock_tolerance);
    require(std::isfinite(max_tracking_error) && max_tracking_error >= 0.0, "max_tracking_error",
            "must be finite and >= 0 [m] (0: off)");
    require(std::isfinite(max_heading_error) && max_heading_error >= 0.0, "max_heading_error",
            "must be finite and >= 0 [rad] (0: off)");
    require(std::isfinite(odom_jump_factor) && (odom_jump_factor >= 1.0 || odom_jump_factor == 0),
            "odom_jump_factor", "must be finite and >= 1 (0: no pose-jump gate)");
    require(std::isfinite(odom_jump_distance) && odom_jump_distance >= 0.0, "odom_jump_distance",
            "must be finite and >= 0 [m]");
    require(std::isfinite(odom_jump_angle) && odom_jump_angle >= 0.0, "odom_jump_angle",
            "must be finite and >= 0 [rad]");
    require(std::isfinite(end_stop_duration) && end_stop_duration >= 0.0, "end_stop_duration",
            "must be finite and >= 0 [s]");
    require(std::isfinite(clock_tolerance) && clock_tolerance >= 0.0, "clock_tolerance",
            "must be finite and >= 0 [s]");
  }

  /// The core's configuration; the name on_reference_end parsed here, once.
  node::CommandSafetyConfig config() const {
    node::CommandSafetyConfig c;
    c.limits.linear = linear.limits;
    c.limits.angular = angular.limits;
    c.max_tracking_error = max_tracking_error;
    c.max_heading_error = max_heading_error;
    c.odom_jump_factor = odom_jump_factor;
    c.odom_jump_distance = odom_jump_distance;
    c.odom_jump_angle = odom_jump_angle;
    c.on_reference_end =
        on_reference_end == "hold" ? node::ReferenceEnd::hold : node::ReferenceEnd::stop;
    c.end_stop_duration = end_stop_duration;
    return c;
  }
};

}  // namespace ros_layer
}  // namespace lpv_tracker
