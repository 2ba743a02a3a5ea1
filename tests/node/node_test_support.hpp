// Shared helpers of the node tests (ControllerCore, FollowPathGoals): stamps and command limits.
#pragma once

#include "lpv_tracker/command_limiter.hpp"
#include "lpv_tracker/node/controller_core.hpp"

namespace lpv_tracker {
namespace node {
namespace test {

/// The stamp of t [s].
inline Stamp at(double t) { return stamp_from_seconds(t); }

/// Symmetric velocity and acceleration limits +-v [unit/s], +-a [unit/s^2], no jerk limit.
inline AxisLimits<double> limits(double v, double a) {
  AxisLimits<double> l;
  l.has_velocity_limits = l.has_acceleration_limits = true;
  l.max_velocity = v;
  l.min_velocity = -v;
  l.max_acceleration = a;
  l.min_acceleration = -a;
  return l;
}

}  // namespace test
}  // namespace node
}  // namespace lpv_tracker
