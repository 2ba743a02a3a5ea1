// Yaw rate psi' of the paper's frame vs the body z rate omega_z the motors produce.
// eq. (5) takes psi' = omega. A robot on a surface turns about its body z axis (the surface
// normal); with roll phi and pitch theta (ZYX Euler angles, no body x/y rate) the ground-plane
// heading changes at psi' = omega_z cos(phi) / cos(theta). The controllers compute a yaw rate
// psi'; the command sent to the wheels is omega_z = psi' cos(theta) / cos(phi).
// On flat ground (theta = phi = 0) both factors are exactly 1: the conversion is the identity,
// bit for bit. Angles [rad], rates [rad/s]; |theta|, |phi| are clamped at max_tilt.
#pragma once

#include <cmath>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// Clamp of |angle| into [0, max_tilt] [rad]; a non-finite angle becomes 0.
template <typename Scalar = double>
inline Scalar clamp_tilt(const Scalar& angle, const Scalar& max_tilt) noexcept {
  if (!is_finite(angle)) return Scalar(0);
  if (angle > max_tilt) return max_tilt;
  if (angle < -max_tilt) return -max_tilt;
  return angle;
}

/// omega_z = psi' cos(theta) / cos(phi): the body z rate [rad/s] that turns the ground-plane
/// heading at yaw_rate [rad/s] with pitch theta and roll phi [rad].
template <typename Scalar = double>
inline Scalar body_rate_from_yaw_rate(const Scalar& yaw_rate, const Scalar& theta,
                                      const Scalar& phi) noexcept {
  using std::cos;
  return yaw_rate * cos(theta) / cos(phi);
}

/// psi' = omega_z cos(phi) / cos(theta): the inverse of body_rate_from_yaw_rate.
template <typename Scalar = double>
inline Scalar yaw_rate_from_body_rate(const Scalar& body_rate, const Scalar& theta,
                                      const Scalar& phi) noexcept {
  using std::cos;
  return body_rate * cos(phi) / cos(theta);
}

}  // namespace lpv_tracker
