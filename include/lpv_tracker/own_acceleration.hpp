// The robot's own acceleration at its IMU, from wheel odometry and the gyro (issue 15): what an
// accelerometer measures besides gravity, to be removed from the specific force before the
// inclination is read from it (eq. 21 assumes it is zero).
//
// A point P of the chassis (the wheel-axle midpoint) moves along body x at the odometry speed v:
// its velocity in the body frame (FLU) is v_P = (v, 0, 0). With the body rate w, the angular
// acceleration alpha and the IMU at r from P (body frame, [m]):
//   a_P   = d(v_P)/dt + w x v_P = (dv/dt, w_z v, -w_y v)          (longitudinal + centripetal)
//   a_IMU = a_P + alpha x r + w x (w x r)                          (lever arm)
// The specific force is f = a_IMU - R^T g_world, so f - a_IMU is gravity alone, in the body frame.
#pragma once

#include <Eigen/Geometry>

#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// The acceleration [m/s^2] of the IMU point, body frame (FLU), from the speed v [m/s] of the
/// reference point along body x and its derivative v_dot [m/s^2], the body rate w [rad/s], the
/// angular acceleration alpha [rad/s^2] and the IMU's position r relative to the reference
/// point [m] (header comment). noexcept, allocation-free.
template <typename Scalar = double>
inline Vector3<Scalar> own_acceleration(const Scalar& v, const Scalar& v_dot,
                                        const Vector3<Scalar>& w, const Vector3<Scalar>& alpha,
                                        const Vector3<Scalar>& r) noexcept {
  Vector3<Scalar> a;
  a << v_dot, w.z() * v, -w.y() * v;  // d(v_P)/dt + w x (v, 0, 0)
  a += alpha.cross(r) + w.cross(w.cross(r));
  return a;
}

}  // namespace lpv_tracker
