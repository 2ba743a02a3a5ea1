// Linearised tracking-error model on a plane pitched by theta along the heading (zero roll),
// docs/design.md section 3.10. The error of eq. (6) is measured in the horizontal XY plane,
// the controller is eq. (8) with the feedforward of eq. (11) (tilt mode feedforward_only):
//   e' = A_s e - D(theta) B K e,  A_s = [[0, w_g, 0], [-w_g, 0, v_r0], [0, 0, 0]],
//   D(theta) = diag(cos theta, 1, g3)  (the middle entry meets B's zero row),
// body-rate command (omega sent as the body z rate): w_g = omega_r / cos theta, g3 = 1 / cos theta;
// yaw-rate command (omega converted to the body rate first): w_g = omega_r, g3 = 1.
// v_r0 is the reference's ground speed [m/s]. theta = 0 gives eq. (10) with v_r = v_r0.
#pragma once

#include <cmath>

#include "lpv_tracker/gain_schedule.hpp"
#include "lpv_tracker/tracking_error.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// How the controller's omega reaches the robot.
enum class OmegaCommand {
  body_rate,  ///< sent as the body z rate: ground yaw rate omega / cos(theta) (today's core)
  yaw_rate,   ///< converted to the body z rate first: ground yaw rate omega
};

/// A_s - D(theta) B K for theta [rad], v_r0 [m/s], omega_r [rad/s].
template <typename Scalar = double>
inline Matrix3<Scalar> inclined_closed_loop_matrix(const Scalar& v_r0, const Scalar& omega_r,
                                                   const Scalar& theta, const Matrix23<Scalar>& K,
                                                   OmegaCommand command) noexcept {
  using std::cos;
  const Scalar c = cos(theta);
  const Scalar g3 = command == OmegaCommand::body_rate ? Scalar(1) / c : Scalar(1);
  Matrix32<Scalar> b = linearised_B<Scalar>();
  b(0, 0) = c;
  b(2, 1) = g3;
  return linearised_A(v_r0, omega_r * g3) - b * K;
}

/// The gain the LPV controller applies at (v_r0, theta) in tilt mode feedforward_only:
/// K(v_r0, cos theta) for a slope-aware schedule, else K(v_r0 / cos theta) (eq. 11).
template <typename Scalar = double>
inline Matrix23<Scalar> applied_gain(const GainSchedule<Scalar>& schedule, const Scalar& v_r0,
                                     const Scalar& theta) noexcept {
  using std::cos;
  const Scalar c = cos(theta);
  return schedule.slope_aware ? schedule.at(v_r0, c).K : schedule.at(v_r0 / c).K;
}

}  // namespace lpv_tracker
