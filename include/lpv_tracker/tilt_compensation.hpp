// Tilt compensation, eq. (11): v_r = v_r0 / cos(theta_hat), so that the ground speed
// v cos(theta) of eq. (5) follows the reference's base ground speed v_r0 on a slope.
#pragma once

#include <cmath>
#include <stdexcept>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

enum class TiltCompensationMode {
  /// No compensation: v_r = v_r0 (the comparison runs).
  off,
  /// The paper: v_r = v_r0 / cos(theta_hat) replaces v_r in the feedforward v_r cos(e3) (and in
  /// the scheduling parameter / nonlinear gains); the feedback part is not scaled.
  feedforward_only,
  /// The whole linear command is divided by cos(theta_hat): the controller runs its flat-ground
  /// law with the ground speed v_r0 and returns v = v_flat / cos(theta_hat), which makes the
  /// ground-plane error dynamics exactly those of eq. (7) with v_r = v_r0.
  whole_command,
};

template <typename Scalar = double>
struct TiltCompensationConfig {
  TiltCompensationMode mode = TiltCompensationMode::feedforward_only;
  /// |theta_hat| is clamped at max_tilt [rad] (in (0, pi/2)); default 60 deg (factor 2).
  Scalar max_tilt = deg_to_rad(Scalar(60));
  /// TrackingController::compute_body_rate sends the body z rate omega_z = psi' cos(theta) /
  /// cos(phi) instead of the yaw rate psi' (body_rate.hpp); false (default) = the paper's
  /// psi' = omega, which keeps the paper reproduction bit for bit (its feedback turns on the
  /// ramps, with a noisy theta_hat on flat ground). Mode off never converts.
  bool body_rate = false;

  void validate() const {
    if (!is_finite(max_tilt) || !(max_tilt > Scalar(0)) || !(max_tilt < pi<Scalar>() / Scalar(2)))
      throw std::invalid_argument("TiltCompensationConfig.max_tilt: must be in (0, pi/2) [rad]");
  }
};

template <typename Scalar = double>
struct TiltCompensation {
  Scalar v_r = Scalar(0);         ///< compensated feedforward speed, eq. (11) [m/s]
  Scalar scale = Scalar(1);       ///< 1 / cos(theta_used) (1 in mode off)
  Scalar theta_used = Scalar(0);  ///< theta_hat after the max_tilt clamp [rad]
  bool clamped = false;           ///< |theta_hat| exceeded max_tilt (or was non-finite)
};

/// eq. (11) with the max_tilt clamp. A non-finite theta_hat is treated as 0 and reported as
/// clamped (the controllers reject it before as invalid input). Mode off ignores theta_hat and
/// returns v_r = v_r0, scale 1, clamped = false.
template <typename Scalar = double>
inline TiltCompensation<Scalar> compensate_tilt(
    const Scalar& v_r0, const Scalar& theta_hat,
    const TiltCompensationConfig<Scalar>& cfg) noexcept {
  using std::cos;
  TiltCompensation<Scalar> r;
  if (cfg.mode == TiltCompensationMode::off) {
    r.v_r = v_r0;
    return r;
  }
  if (!is_finite(theta_hat)) {
    r.theta_used = Scalar(0);
    r.clamped = true;
  } else if (theta_hat > cfg.max_tilt) {
    r.theta_used = cfg.max_tilt;
    r.clamped = true;
  } else if (theta_hat < -cfg.max_tilt) {
    r.theta_used = -cfg.max_tilt;
    r.clamped = true;
  } else {
    r.theta_used = theta_hat;
  }
  r.scale = Scalar(1) / cos(r.theta_used);
  r.v_r = v_r0 * r.scale;
  return r;
}

}  // namespace lpv_tracker
