// The controller node's parameters of the time-parameterisation of untimed paths (docs/ros.md
// "Planner paths"; path_timing.hpp), read into the core's PathTimingConfig: each limit is the
// smaller of its ~path_* value and ~path_limit_fraction of the command limit (~linear/x/...,
// ~angular/z/...) where that limit is on.
#pragma once

#include <cmath>
#include <limits>

#include "lpv_tracker/command_limiter.hpp"
#include "lpv_tracker/path_timing.hpp"
#include "ros_params.hpp"

namespace lpv_tracker {
namespace ros_layer {

struct PathTimingParams {
  double path_max_velocity = 0.3;              ///< [m/s]
  double path_max_acceleration = 0.3;          ///< [m/s^2], speeding up and braking
  double path_max_angular_velocity = 1.0;      ///< [rad/s]
  double path_max_angular_acceleration = 0.0;  ///< [rad/s^2] inside arcs, 0 = no bound
  double path_max_curvature = 2.0;             ///< [1/m] of the corner fillets (radius 0.5 m)
  double path_limit_fraction = 0.8;            ///< of the command limits, in (0, 1]
  double path_simplify_tolerance = 0.05;       ///< [m] Douglas-Peucker, 0 = off

  void read(ParamReader& r) {
    r.get("path_max_velocity", path_max_velocity);
    r.get("path_max_acceleration", path_max_acceleration);
    r.get("path_max_angular_velocity", path_max_angular_velocity);
    r.get("path_max_angular_acceleration", path_max_angular_acceleration);
    r.get("path_max_curvature", path_max_curvature);
    r.get("path_limit_fraction", path_limit_fraction);
    r.get("path_simplify_tolerance", path_simplify_tolerance);
    require_positive(path_max_velocity, "path_max_velocity", "[m/s]");
    require_positive(path_max_acceleration, "path_max_acceleration", "[m/s^2]");
    require_positive(path_max_angular_velocity, "path_max_angular_velocity", "[rad/s]");
    require(std::isfinite(path_max_angular_acceleration) && path_max_angular_acceleration >= 0.0,
            "path_max_angular_acceleration", "must be finite and >= 0 [rad/s^2] (0: no bound)");
    require_positive(path_max_curvature, "path_max_curvature", "[1/m]");
    require(std::isfinite(path_limit_fraction) && path_limit_fraction > 0.0 &&
                path_limit_fraction <= 1.0,
            "path_limit_fraction", "must be in (0, 1]");
    require(std::isfinite(path_simplify_tolerance) && path_simplify_tolerance >= 0.0,
            "path_simplify_tolerance", "must be finite and >= 0 [m] (0: off)");
  }

  /// The core's timing limits within `limits` (validated by SafetyParams::read).
  PathTimingConfig<double> config(const CommandLimits<double>& limits) const {
    PathTimingConfig<double> c;
    c.max_velocity = path_max_velocity;
    c.max_acceleration = path_max_acceleration;
    c.max_angular_velocity = path_max_angular_velocity;
    c.max_angular_acceleration = path_max_angular_acceleration > 0.0
                                     ? path_max_angular_acceleration
                                     : std::numeric_limits<double>::infinity();
    c.smoothing.max_curvature = path_max_curvature;
    c.smoothing.simplify_tolerance = path_simplify_tolerance;
    return path_timing_within(limits, c, path_limit_fraction);
  }
};

}  // namespace ros_layer
}  // namespace lpv_tracker
