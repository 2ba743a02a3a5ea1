// Unicycle kinematics: the planar model eq. (1) and the tilted model eq. (5), plus exact
// one-step integration for constant (v, omega) over a step (and constant theta for eq. (5)).
#pragma once

#include <cmath>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/body_rate.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// eq. (1): (x', y', psi') [m/s, m/s, rad/s] for body speed v [m/s] and yaw rate omega [rad/s].
template <typename Scalar = double>
inline Vector3<Scalar> planar_rates(const Pose2<Scalar>& pose,
                                    const Command<Scalar>& cmd) noexcept {
  using std::cos;
  using std::sin;
  return Vector3<Scalar>(cmd.v * cos(pose.psi), cmd.v * sin(pose.psi), cmd.omega);
}

/// Time derivative of the tilted model, eq. (5).
template <typename Scalar = double>
struct TiltedRates {
  Scalar x_dot = Scalar(0);    ///< [m/s]
  Scalar y_dot = Scalar(0);    ///< [m/s]
  Scalar z_dot = Scalar(0);    ///< [m/s]
  Scalar psi_dot = Scalar(0);  ///< [rad/s]
};

/// eq. (5): x' = v cos(psi) cos(theta), y' = v sin(psi) cos(theta), z' = v sin(theta),
/// psi' = omega; theta [rad] is the inclination, positive when climbing.
template <typename Scalar = double>
inline TiltedRates<Scalar> tilted_rates(const TiltedPose<Scalar>& pose, const Command<Scalar>& cmd,
                                        const Scalar& theta) noexcept {
  using std::cos;
  using std::sin;
  const Scalar ground = cmd.v * cos(theta);
  return {ground * cos(pose.psi), ground * sin(pose.psi), cmd.v * sin(theta), cmd.omega};
}

/// Exact integration of eq. (1) over dt [s] with constant (v, omega): the robot moves on a
/// circular arc; the chord form dx = v dt sinc(omega dt / 2) cos(psi + omega dt / 2) is exact
/// and has no singularity at omega = 0 (sinc's Taylor branch). psi is wrapped into (-pi, pi].
template <typename Scalar = double>
inline Pose2<Scalar> step_planar(const Pose2<Scalar>& pose, const Command<Scalar>& cmd,
                                 const Scalar& dt) noexcept {
  using std::cos;
  using std::sin;
  const Scalar half = cmd.omega * dt / Scalar(2);
  const Scalar chord = cmd.v * dt * sinc(half);
  const Scalar mid = pose.psi + half;
  return {pose.x + chord * cos(mid), pose.y + chord * sin(mid),
          wrap_angle(pose.psi + cmd.omega * dt)};
}

/// Exact integration of eq. (5) over dt [s] with constant (v, omega) and constant theta [rad]:
/// the ground track is a circular arc travelled at ground speed v cos(theta), z rises by
/// v sin(theta) dt.
template <typename Scalar = double>
inline TiltedPose<Scalar> step_tilted(const TiltedPose<Scalar>& pose, const Command<Scalar>& cmd,
                                      const Scalar& theta, const Scalar& dt) noexcept {
  using std::cos;
  using std::sin;
  const Scalar half = cmd.omega * dt / Scalar(2);
  const Scalar chord = cmd.v * cos(theta) * dt * sinc(half);
  const Scalar mid = pose.psi + half;
  return {pose.x + chord * cos(mid), pose.y + chord * sin(mid), pose.z + cmd.v * sin(theta) * dt,
          wrap_angle(pose.psi + cmd.omega * dt)};
}

/// eq. (5) with cmd.omega the body z rate omega_z [rad/s] the motors turn (body_rate.hpp):
/// psi' = omega_z cos(phi) / cos(theta); phi [rad] is the roll (+ = left side up). With
/// theta = phi = 0 this equals tilted_rates.
template <typename Scalar = double>
inline TiltedRates<Scalar> tilted_rates_body_rate(const TiltedPose<Scalar>& pose,
                                                  const Command<Scalar>& cmd, const Scalar& theta,
                                                  const Scalar& phi) noexcept {
  const Command<Scalar> yaw{cmd.v, yaw_rate_from_body_rate(cmd.omega, theta, phi)};
  return tilted_rates(pose, yaw, theta);
}

/// step_tilted with cmd.omega the body z rate [rad/s] and constant roll phi [rad]: the ground
/// track turns at psi' = omega_z cos(phi) / cos(theta).
template <typename Scalar = double>
inline TiltedPose<Scalar> step_tilted_body_rate(const TiltedPose<Scalar>& pose,
                                                const Command<Scalar>& cmd, const Scalar& theta,
                                                const Scalar& phi, const Scalar& dt) noexcept {
  const Command<Scalar> yaw{cmd.v, yaw_rate_from_body_rate(cmd.omega, theta, phi)};
  return step_tilted(pose, yaw, theta, dt);
}

/// Planar part of a tilted pose.
template <typename Scalar = double>
inline Pose2<Scalar> planar(const TiltedPose<Scalar>& pose) noexcept {
  return {pose.x, pose.y, pose.psi};
}

}  // namespace lpv_tracker
