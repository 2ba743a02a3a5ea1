// Differential-drive conversion between the body command (v, omega) and wheel speeds [rad/s]:
//   w_left = (v - omega b / 2) / r,  w_right = (v + omega b / 2) / r,
//   v = r (w_right + w_left) / 2,    omega = r (w_right - w_left) / b,
// with wheel radius r [m] and track width b [m]. Saturation scales both wheels by the same
// factor, which keeps the curvature omega / v.
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>

#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct DiffDriveConfig {
  Scalar wheel_radius = Scalar(0.1);  ///< r [m], > 0
  Scalar track_width = Scalar(0.4);   ///< b, distance between the wheel contact points [m], > 0
  /// Largest |wheel speed| [rad/s], > 0; +infinity disables saturation.
  Scalar max_wheel_speed = std::numeric_limits<Scalar>::infinity();

  void validate() const {
    if (!is_finite(wheel_radius) || !(wheel_radius > Scalar(0)))
      throw std::invalid_argument("DiffDriveConfig.wheel_radius: must be finite and > 0 [m]");
    if (!is_finite(track_width) || !(track_width > Scalar(0)))
      throw std::invalid_argument("DiffDriveConfig.track_width: must be finite and > 0 [m]");
    if (!(max_wheel_speed > Scalar(0)))
      throw std::invalid_argument("DiffDriveConfig.max_wheel_speed: must be > 0 [rad/s]");
  }
};

template <typename Scalar = double>
struct WheelSpeeds {
  Scalar left = Scalar(0);   ///< [rad/s], positive drives the robot forward
  Scalar right = Scalar(0);  ///< [rad/s]
  bool saturated = false;    ///< both wheels were scaled down to max_wheel_speed
  bool invalid = false;      ///< non-finite command (or overflowing speeds): zero wheel speeds
};

/// (v [m/s], omega [rad/s]) -> wheel speeds [rad/s] with curvature-keeping saturation.
template <typename Scalar = double>
inline WheelSpeeds<Scalar> to_wheel_speeds(const Command<Scalar>& cmd,
                                           const DiffDriveConfig<Scalar>& cfg) noexcept {
  using std::abs;
  WheelSpeeds<Scalar> w;
  if (!is_finite(cmd.v) || !is_finite(cmd.omega)) {
    w.invalid = true;
    return w;
  }
  const Scalar half = cmd.omega * cfg.track_width / Scalar(2);
  w.left = (cmd.v - half) / cfg.wheel_radius;
  w.right = (cmd.v + half) / cfg.wheel_radius;
  if (!is_finite(w.left) || !is_finite(w.right)) {  // a finite but huge command overflowed
    w = WheelSpeeds<Scalar>{};
    w.invalid = true;
    return w;
  }
  const Scalar largest = abs(w.left) > abs(w.right) ? abs(w.left) : abs(w.right);
  if (largest > cfg.max_wheel_speed) {
    const Scalar k = cfg.max_wheel_speed / largest;
    w.left *= k;
    w.right *= k;
    w.saturated = true;
  }
  return w;
}

/// Wheel speeds [rad/s] -> (v [m/s], omega [rad/s]).
template <typename Scalar = double>
inline Command<Scalar> from_wheel_speeds(const Scalar& left, const Scalar& right,
                                         const DiffDriveConfig<Scalar>& cfg) noexcept {
  return {cfg.wheel_radius * (right + left) / Scalar(2),
          cfg.wheel_radius * (right - left) / cfg.track_width};
}

}  // namespace lpv_tracker
