// Velocity, acceleration and jerk limits on the body command (v [m/s], omega [rad/s]), named
// and defaulted as ROS diff_drive_controller's speed limiter (linear/x/..., angular/z/...:
// has_velocity_limits, min/max_velocity, has_acceleration_limits, min/max_acceleration,
// has_jerk_limits, max_jerk; every limit off by default).
//
// One step, limit(desired, dt), keeps the curvature omega / v where it can:
//   1. velocity: when v or omega is beyond its velocity limit, both are scaled by the same
//      factor k in [0, 1] (the largest that brings both within): the curvature is kept exactly;
//   2. acceleration (and jerk): the command moves from the previous one towards that target
//      along the straight line between them, u = u_prev + s (u_target - u_prev), with the
//      largest s in [0, 1] for which every axis's change respects min/max_acceleration * dt and
//      the change of acceleration max_jerk * dt. From rest (or a command of the same
//      curvature) the curvature is kept; otherwise the command turns towards it step by step;
//   3. only when the jerk limit admits no such s (e.g. it forbids stopping the acceleration of
//      one axis), each axis is limited on its own (curvature not kept), and the velocity limits
//      are applied last: velocity limits always hold, as in diff_drive_controller.
// A non-finite desired command is a target of zero (a stop, itself limited) with invalid_input;
// the output is never NaN. dt <= 0 or non-finite: the previous command again (no time passed).
// Every limited step is flagged (ControlFlag, control_status.hpp). noexcept, allocation-free.
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "lpv_tracker/control_status.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// The limits of one axis (linear x [m/s, m/s^2, m/s^3] or angular z [rad/s, ...]).
template <typename Scalar = double>
struct AxisLimits {
  bool has_velocity_limits = false;
  Scalar min_velocity = Scalar(0);  ///< <= 0 (the ROS parameter defaults to -max_velocity)
  Scalar max_velocity = Scalar(0);  ///< > 0
  bool has_acceleration_limits = false;
  Scalar min_acceleration = Scalar(0);  ///< < 0, braking (defaults to -max_acceleration)
  Scalar max_acceleration = Scalar(0);  ///< > 0
  bool has_jerk_limits = false;
  Scalar max_jerk = Scalar(0);  ///< > 0, |change of acceleration| / dt

  bool any() const noexcept {
    return has_velocity_limits || has_acceleration_limits || has_jerk_limits;
  }

  /// Throws std::invalid_argument("<prefix>.max_velocity: ...") for a bad enabled limit.
  void validate(const std::string& prefix) const {
    auto need = [&prefix](bool ok, const char* field, const char* why) {
      if (!ok) throw std::invalid_argument(prefix + "." + field + ": " + why);
    };
    if (has_velocity_limits) {
      need(is_finite(max_velocity) && max_velocity > Scalar(0), "max_velocity",
           "must be finite and > 0");
      need(is_finite(min_velocity) && !(min_velocity > Scalar(0)), "min_velocity",
           "must be finite and <= 0");
    }
    if (has_acceleration_limits) {
      need(is_finite(max_acceleration) && max_acceleration > Scalar(0), "max_acceleration",
           "must be finite and > 0");
      need(is_finite(min_acceleration) && min_acceleration < Scalar(0), "min_acceleration",
           "must be finite and < 0");
    }
    if (has_jerk_limits)
      need(is_finite(max_jerk) && max_jerk > Scalar(0), "max_jerk", "must be finite and > 0");
  }
};

template <typename Scalar = double>
struct CommandLimits {
  AxisLimits<Scalar> linear{};   ///< v: linear/x
  AxisLimits<Scalar> angular{};  ///< omega: angular/z

  bool any() const noexcept { return linear.any() || angular.any(); }
  void validate() const {
    linear.validate("CommandLimits.linear.x");
    angular.validate("CommandLimits.angular.z");
  }
};

template <typename Scalar = double>
struct LimitedCommand {
  Command<Scalar> command{};  ///< what to send [m/s, rad/s]
  ControlFlags flags{};       ///< velocity/acceleration/jerk_limited, invalid_input
};

template <typename Scalar = double>
class CommandLimiter {
 public:
  explicit CommandLimiter(const CommandLimits<Scalar>& limits = {}) : limits_(limits) {
    limits_.validate();
  }

  const CommandLimits<Scalar>& limits() const noexcept { return limits_; }
  /// New limits from the next step on, the last command (the robot's state) kept. Validates
  /// first (std::invalid_argument naming the field, nothing changed).
  void set_limits(const CommandLimits<Scalar>& limits) {
    limits.validate();
    limits_ = limits;
  }
  /// The command of the last step (the robot's state as the limiter sees it).
  const Command<Scalar>& last() const noexcept { return last_; }
  /// Starts again from `command` with zero acceleration (e.g. the robot known at rest).
  void reset(const Command<Scalar>& command = {}) noexcept {
    last_ = command;
    accel_v_ = accel_w_ = Scalar(0);
  }

  /// One step of dt [s] towards `desired` (see the header comment for the rule).
  LimitedCommand<Scalar> limit(const Command<Scalar>& desired, const Scalar& dt) noexcept {
    LimitedCommand<Scalar> out;
    Command<Scalar> target = desired;
    if (!is_finite(target.v) || !is_finite(target.omega)) {
      target = Command<Scalar>{};
      out.flags.set(ControlFlag::invalid_input);
    }
    if (!is_finite(dt) || !(dt > Scalar(0))) {
      out.command = last_;
      return out;
    }
    if (scale_to_velocity_limits(target)) out.flags.set(ControlFlag::velocity_limited);
    Command<Scalar> u = target;
    if (limits_.linear.has_acceleration_limits || limits_.angular.has_acceleration_limits ||
        limits_.linear.has_jerk_limits || limits_.angular.has_jerk_limits)
      u = limit_change(target, dt, out.flags);
    // exact bounds after rounding; after step 3, the velocity limits win over the jerk limit
    const Command<Scalar> before = u;
    clamp_velocity(limits_.linear, u.v);
    clamp_velocity(limits_.angular, u.omega);
    if (out.flags.has(ControlFlag::jerk_limited) && (u.v != before.v || u.omega != before.omega))
      out.flags.set(ControlFlag::velocity_limited);
    accel_v_ = (u.v - last_.v) / dt;
    accel_w_ = (u.omega - last_.omega) / dt;
    last_ = u;
    out.command = u;
    return out;
  }

 private:
  static Scalar inf() noexcept { return std::numeric_limits<Scalar>::infinity(); }

  /// Step 1: scales both axes by the largest k in [0, 1] that brings both within their
  /// velocity limits. Returns whether it scaled.
  bool scale_to_velocity_limits(Command<Scalar>& t) const noexcept {
    Scalar k = Scalar(1);
    shrink_factor(limits_.linear, t.v, k);
    shrink_factor(limits_.angular, t.omega, k);
    if (!(k < Scalar(1))) return false;
    t.v *= k;
    t.omega *= k;
    return true;
  }

  static void shrink_factor(const AxisLimits<Scalar>& l, const Scalar& x, Scalar& k) noexcept {
    if (!l.has_velocity_limits) return;
    if (x > l.max_velocity && l.max_velocity / x < k) k = l.max_velocity / x;
    if (x < l.min_velocity && l.min_velocity / x < k) k = l.min_velocity / x;
  }

  static void clamp_velocity(const AxisLimits<Scalar>& l, Scalar& x) noexcept {
    if (!l.has_velocity_limits) return;
    if (x > l.max_velocity) x = l.max_velocity;
    if (x < l.min_velocity) x = l.min_velocity;
  }

  /// Bounds [lo, hi] on one axis's change over dt: acceleration, and jerk if with_jerk.
  struct ChangeBounds {
    Scalar lo, hi;
  };
  static ChangeBounds bounds(const AxisLimits<Scalar>& l, const Scalar& accel_prev,
                             const Scalar& dt, bool with_jerk) noexcept {
    ChangeBounds b{-inf(), inf()};
    if (l.has_acceleration_limits) b = {l.min_acceleration * dt, l.max_acceleration * dt};
    if (with_jerk && l.has_jerk_limits) {
      const Scalar jlo = (accel_prev - l.max_jerk * dt) * dt;
      const Scalar jhi = (accel_prev + l.max_jerk * dt) * dt;
      if (jlo > b.lo) b.lo = jlo;
      if (jhi < b.hi) b.hi = jhi;
      if (b.lo > b.hi) b.lo = b.hi;  // only if the previous acceleration broke the limit
    }
    return b;
  }

  /// Narrows [s_lo, s_hi] to the s for which lo <= s d <= hi.
  static void narrow(const ChangeBounds& b, const Scalar& d, Scalar& s_lo, Scalar& s_hi) noexcept {
    if (d > Scalar(0)) {
      if (b.lo / d > s_lo) s_lo = b.lo / d;
      if (b.hi / d < s_hi) s_hi = b.hi / d;
    } else if (d < Scalar(0)) {
      if (b.hi / d > s_lo) s_lo = b.hi / d;
      if (b.lo / d < s_hi) s_hi = b.lo / d;
    } else if (b.lo > Scalar(0) || b.hi < Scalar(0)) {
      s_lo = inf();  // no change wanted, but the jerk limit forbids none
    }
  }

  static Scalar clamp(const Scalar& x, const ChangeBounds& b) noexcept {
    return x < b.lo ? b.lo : (x > b.hi ? b.hi : x);
  }

  /// Steps 2 and 3.
  Command<Scalar> limit_change(const Command<Scalar>& t, const Scalar& dt,
                               ControlFlags& flags) const noexcept {
    const Scalar dv = t.v - last_.v, dw = t.omega - last_.omega;
    const ChangeBounds bv = bounds(limits_.linear, accel_v_, dt, true);
    const ChangeBounds bw = bounds(limits_.angular, accel_w_, dt, true);
    Scalar s_lo = Scalar(0), s_hi = Scalar(1);
    narrow(bv, dv, s_lo, s_hi);
    narrow(bw, dw, s_lo, s_hi);
    if (!(s_lo <= s_hi)) {  // step 3: each axis on its own
      flags.set(ControlFlag::jerk_limited);
      return {last_.v + clamp(dv, bv), last_.omega + clamp(dw, bw)};
    }
    if (!(s_hi < Scalar(1))) return t;  // the target is within reach: exactly the target
    Scalar s_acc_lo = Scalar(0), s_acc_hi = Scalar(1);  // acceleration alone
    narrow(bounds(limits_.linear, accel_v_, dt, false), dv, s_acc_lo, s_acc_hi);
    narrow(bounds(limits_.angular, accel_w_, dt, false), dw, s_acc_lo, s_acc_hi);
    flags.set(s_hi < s_acc_hi ? ControlFlag::jerk_limited : ControlFlag::acceleration_limited);
    return {last_.v + s_hi * dv, last_.omega + s_hi * dw};
  }

  CommandLimits<Scalar> limits_;
  Command<Scalar> last_{};
  Scalar accel_v_ = Scalar(0), accel_w_ = Scalar(0);  ///< of the last step [m/s^2, rad/s^2]
};

}  // namespace lpv_tracker
