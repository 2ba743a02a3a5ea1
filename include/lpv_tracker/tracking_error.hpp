// Tracking error in the robot frame, eq. (6), its dynamics eq. (7) and the linearised model
// eq. (10). Signs as in docs/design.md section 2.
#pragma once

#include <cmath>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/body_rate.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// e3 of eq. (6): wrap(psi_r - psi) [rad] in (-pi, pi].
template <typename Scalar = double>
inline Scalar heading_error(const Pose2<Scalar>& pose, const Pose2<Scalar>& reference) noexcept {
  return wrap_angle(reference.psi - pose.psi);
}

/// eq. (6): e1 along-track [m], e2 cross-track [m] (positive = reference to the robot's left),
/// e3 = wrap(psi_r - psi) [rad] in (-pi, pi].
template <typename Scalar = double>
inline Vector3<Scalar> tracking_error(const Pose2<Scalar>& pose,
                                      const Pose2<Scalar>& reference) noexcept {
  using std::cos;
  using std::sin;
  const Scalar dx = reference.x - pose.x;
  const Scalar dy = reference.y - pose.y;
  const Scalar c = cos(pose.psi);
  const Scalar s = sin(pose.psi);
  return Vector3<Scalar>(c * dx + s * dy, -s * dx + c * dy, heading_error(pose, reference));
}

/// e3 of eq. (6) against a reference sample.
template <typename Scalar = double>
inline Scalar heading_error(const Pose2<Scalar>& pose,
                            const ReferenceSample<Scalar>& reference) noexcept {
  return wrap_angle(reference.psi - pose.psi);
}

/// eq. (6) against a reference sample.
template <typename Scalar = double>
inline Vector3<Scalar> tracking_error(const Pose2<Scalar>& pose,
                                      const ReferenceSample<Scalar>& reference) noexcept {
  return tracking_error(pose, Pose2<Scalar>{reference.x, reference.y, reference.psi});
}

/// eq. (7): e' for robot inputs cmd = (v [m/s], omega [rad/s]) and feedforward v_r [m/s],
/// omega_r [rad/s]: e1' = omega e2 - v + v_r cos e3, e2' = -omega e1 + v_r sin e3,
/// e3' = omega_r - omega.
template <typename Scalar = double>
inline Vector3<Scalar> error_dynamics(const Vector3<Scalar>& e, const Command<Scalar>& cmd,
                                      const Scalar& v_r, const Scalar& omega_r) noexcept {
  using std::cos;
  using std::sin;
  return Vector3<Scalar>(cmd.omega * e(1) - cmd.v + v_r * cos(e(2)),
                         -cmd.omega * e(0) + v_r * sin(e(2)), omega_r - cmd.omega);
}

/// eq. (7) for the tilted model eq. (5) driven by body commands: cmd = (v along the surface
/// [m/s], body z rate omega_z [rad/s]), pitch theta and roll phi [rad]. The ground speed is
/// v cos(theta), the yaw rate psi' = omega_z cos(phi) / cos(theta) (body_rate.hpp); v_r0 [m/s]
/// is the reference's ground speed. Equals error_dynamics for theta = phi = 0.
template <typename Scalar = double>
inline Vector3<Scalar> error_dynamics_body_rate(const Vector3<Scalar>& e,
                                                const Command<Scalar>& cmd, const Scalar& v_r0,
                                                const Scalar& omega_r, const Scalar& theta,
                                                const Scalar& phi) noexcept {
  using std::cos;
  const Command<Scalar> ground{cmd.v * cos(theta), yaw_rate_from_body_rate(cmd.omega, theta, phi)};
  return error_dynamics(e, ground, v_r0, omega_r);
}

/// eq. (10)/(12): A(v_r, omega_r) = [[0, omega_r, 0], [-omega_r, 0, v_r], [0, 0, 0]].
template <typename Scalar = double>
inline Matrix3<Scalar> linearised_A(const Scalar& v_r, const Scalar& omega_r) noexcept {
  Matrix3<Scalar> a = Matrix3<Scalar>::Zero();
  a(0, 1) = omega_r;
  a(1, 0) = -omega_r;
  a(1, 2) = v_r;
  return a;
}

/// eq. (10): B = [[1, 0], [0, 0], [0, 1]]; inputs (v_v, v_omega) with [v_v; v_omega] = -K e.
template <typename Scalar = double>
inline Matrix32<Scalar> linearised_B() noexcept {
  Matrix32<Scalar> b = Matrix32<Scalar>::Zero();
  b(0, 0) = Scalar(1);
  b(2, 1) = Scalar(1);
  return b;
}

/// Closed-loop matrix A(v_r, omega_r) - B K of the linearised error model.
template <typename Scalar = double>
inline Matrix3<Scalar> closed_loop_matrix(const Scalar& v_r, const Scalar& omega_r,
                                          const Matrix23<Scalar>& K) noexcept {
  return linearised_A(v_r, omega_r) - linearised_B<Scalar>() * K;
}

}  // namespace lpv_tracker
