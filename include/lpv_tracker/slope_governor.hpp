// A traction- and torque-aware speed governor (not in the paper; docs/design.md section 3.12).
// It time-scales the reference: the governed reference follows the same path at the speed
// k v_r0(tau), k in [0, 1], with reference time tau' = k, so that on the estimated slope theta
// the robot's wheels can deliver the traction the motion needs, within margins:
//
//   u = g sin(theta) + a                      along-slope traction per unit mass [m/s^2]
//   torque:   |u| m r / 2 <= eta_t tau_max     (per driven wheel)
//   friction: |u| <= eta_mu mu N_w / m,  N_w / m = g cos(theta) (1 - d / c) + u h / c
//   loads:    N_c >= 0 and N_w >= 0,      N_c / m = (g d cos(theta) - u h) / c
//
// (m total mass, r wheel radius, (d, h) the CoM ahead of and above the axle's ground point,
// c the caster contact ahead of it, signed; the caster carries no traction.) The interval of
// feasible u gives the acceleration range [u_lo - g sin(theta), u_hi - g sin(theta)]. When it
// excludes 0 the robot can neither hold nor brake on that slope (it would stall climbing or
// slide descending): the governor brings the reference to a stop and holds it there while the
// slope stays infeasible. The speed is capped so the robot can stop within stop_distance with
// the braking available, v <= sqrt(2 b stop_distance), b = g sin(theta) - u_lo.
// The reference is driven forward only (v_r0 > 0), so theta is the slope along the motion.
// noexcept, allocation-free steps; configs validate() with std::invalid_argument.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct SlopeGovernorConfig {
  Scalar mass = Scalar(6.8);              ///< whole robot [kg]
  Scalar wheel_radius = Scalar(0.075);    ///< driven wheels [m]
  Scalar max_wheel_torque = Scalar(3.0);  ///< motor torque limit per driven wheel [N m]
  Scalar com_ahead = Scalar(0.055);       ///< robot CoM ahead of the axle (signed, d) [m]
  Scalar com_height = Scalar(0.062);      ///< robot CoM above the ground (h) [m]
  Scalar caster_ahead = Scalar(0.33);     ///< caster contact ahead of the axle (signed, c) [m]
  Scalar friction = Scalar(1.0);          ///< Coulomb coefficient mu of the worst surface [-]
  Scalar torque_margin = Scalar(0.9);     ///< usable fraction eta_t of the torque, (0, 1]
  Scalar friction_margin = Scalar(0.9);   ///< usable fraction eta_mu of the friction, (0, 1]
  Scalar max_acceleration = Scalar(0.5);  ///< cap on the governor's own speed changes [m/s^2]
  Scalar stop_distance = Scalar(0.1);     ///< the robot can stop within this [m]
  Scalar gravity = Scalar(9.81);          ///< [m/s^2]

  /// Throws std::invalid_argument("SlopeGovernorConfig.<field>: ...").
  void validate() const {
    auto need = [](bool ok, const char* field, const char* why) {
      if (!ok)
        throw std::invalid_argument(std::string("SlopeGovernorConfig.") + field + ": " + why);
    };
    auto positive = [](const Scalar& x) { return is_finite(x) && x > Scalar(0); };
    auto fraction = [](const Scalar& x) { return is_finite(x) && x > Scalar(0) && x <= Scalar(1); };
    need(positive(mass), "mass", "must be finite and > 0 [kg]");
    need(positive(wheel_radius), "wheel_radius", "must be finite and > 0 [m]");
    need(positive(max_wheel_torque), "max_wheel_torque", "must be finite and > 0 [N m]");
    need(is_finite(caster_ahead) && caster_ahead != Scalar(0), "caster_ahead",
         "must be finite and non-zero [m]");
    need(is_finite(com_ahead) && com_ahead * caster_ahead >= Scalar(0) &&
             std::abs(com_ahead) < std::abs(caster_ahead),
         "com_ahead", "must be finite, between the axle and the caster [m]");
    need(positive(com_height), "com_height", "must be finite and > 0 [m]");
    need(positive(friction), "friction", "must be finite and > 0 [-]");
    need(fraction(torque_margin), "torque_margin", "must be in (0, 1] [-]");
    need(fraction(friction_margin), "friction_margin", "must be in (0, 1] [-]");
    need(positive(max_acceleration), "max_acceleration", "must be finite and > 0 [m/s^2]");
    need(positive(stop_distance), "stop_distance", "must be finite and > 0 [m]");
    need(positive(gravity), "gravity", "must be finite and > 0 [m/s^2]");
  }
};

/// What the wheels allow on one slope.
template <typename Scalar = double>
struct SlopeLimits {
  Scalar traction_min = Scalar(0);  ///< u_lo [m/s^2]
  Scalar traction_max = Scalar(0);  ///< u_hi [m/s^2]
  Scalar accel_min = Scalar(0);     ///< u_lo - g sin(theta): the hardest braking (< 0) [m/s^2]
  Scalar accel_max = Scalar(0);     ///< u_hi - g sin(theta) [m/s^2]
  Scalar speed_max = Scalar(0);     ///< sqrt(2 b stop_distance), 0 when not holdable [m/s]
  bool holdable = false;            ///< accel_min <= 0 <= accel_max: can stand and brake
};

/// The model of the header at slope theta [rad] (positive nose up, the direction of travel).
/// A non-finite theta gives holdable = false and zero limits.
template <typename Scalar = double>
inline SlopeLimits<Scalar> slope_limits(const SlopeGovernorConfig<Scalar>& cfg,
                                        const Scalar& theta) noexcept {
  using std::cos;
  using std::sin;
  using std::sqrt;
  SlopeLimits<Scalar> out;
  if (!is_finite(theta)) return out;
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const Scalar g = cfg.gravity, c = cfg.caster_ahead, d = cfg.com_ahead, h = cfg.com_height;
  const Scalar gs = g * sin(theta), gc = g * cos(theta);
  Scalar lo = -inf, hi = inf;
  // alpha u <= beta, one linear constraint on u at a time.
  auto constrain = [&lo, &hi, &inf](const Scalar& alpha, const Scalar& beta) {
    if (alpha > Scalar(0)) {
      hi = std::min(hi, beta / alpha);
    } else if (alpha < Scalar(0)) {
      lo = std::max(lo, beta / alpha);
    } else if (beta < Scalar(0)) {
      lo = inf;  // 0 <= beta < 0: nothing is feasible
    }
  };
  const Scalar u_torque =
      Scalar(2) * cfg.torque_margin * cfg.max_wheel_torque / (cfg.mass * cfg.wheel_radius);
  constrain(Scalar(1), u_torque);   //  u <= U_t
  constrain(Scalar(-1), u_torque);  // -u <= U_t
  const Scalar mu = cfg.friction_margin * cfg.friction;
  const Scalar wheel_load = gc * (Scalar(1) - d / c);  // N_w / m = wheel_load + u h / c
  constrain(Scalar(1) - mu * h / c, mu * wheel_load);   //  u <= mu N_w / m
  constrain(Scalar(-1) - mu * h / c, mu * wheel_load);  // -u <= mu N_w / m
  constrain(-h / c, wheel_load);                        // N_w >= 0
  constrain(h / c, g * d * cos(theta) / c);             // N_c >= 0
  if (!(lo <= hi)) return out;
  out.traction_min = lo;
  out.traction_max = hi;
  out.accel_min = lo - gs;
  out.accel_max = hi - gs;
  out.holdable = out.accel_min <= Scalar(0) && out.accel_max >= Scalar(0);
  if (out.holdable) out.speed_max = sqrt(Scalar(2) * -out.accel_min * cfg.stop_distance);
  return out;
}

/// One governed control period.
template <typename Scalar = double>
struct GovernedReference {
  ReferenceSample<Scalar> sample{};  ///< at reference time tau, v_r0 and omega_r scaled by k
  Scalar scale = Scalar(1);          ///< k in [0, 1]
  Scalar reference_time = Scalar(0); ///< tau [s]
  SlopeLimits<Scalar> limits{};      ///< at the theta_hat of this step
  bool limited = false;              ///< k < 1
  bool infeasible = false;           ///< !limits.holdable: stopping, or held
};

template <typename Scalar = double>
class SlopeGovernor {
 public:
  explicit SlopeGovernor(const SlopeGovernorConfig<Scalar>& cfg) : cfg_(cfg) { cfg_.validate(); }

  const SlopeGovernorConfig<Scalar>& config() const noexcept { return cfg_; }
  Scalar reference_time() const noexcept { return tau_; }
  Scalar scale() const noexcept { return k_; }
  /// Back to the reference's start at full speed (k = 1).
  void reset() noexcept {
    tau_ = Scalar(0);
    k_ = Scalar(1);
  }

  /// The reference for this period (at tau with the current k), then advances tau by dt with
  /// the k chosen for the next period from theta_hat [rad]. dt <= 0 or non-finite: no advance.
  GovernedReference<Scalar> step(const ReferenceTrajectory<Scalar>& reference,
                                 const Scalar& theta_hat, const Scalar& dt) noexcept {
    GovernedReference<Scalar> out;
    const ReferenceSample<Scalar> now = reference.evaluate(tau_);
    out.sample = now;
    out.sample.v_r0 = k_ * now.v_r0;
    out.sample.omega_r = k_ * now.omega_r;
    out.scale = k_;
    out.reference_time = tau_;
    out.limits = slope_limits(cfg_, theta_hat);
    out.infeasible = !out.limits.holdable;
    out.limited = k_ < Scalar(1);
    if (!(dt > Scalar(0)) || !is_finite(dt)) return out;

    const Scalar v0_next = reference.evaluate(tau_ + k_ * dt).v_r0;
    const Scalar v_now = k_ * now.v_r0;
    Scalar v_want = out.infeasible ? Scalar(0) : std::min(v0_next, out.limits.speed_max);
    // The governor's own speed change within what the wheels allow (and its cap); braking
    // always gets at least the cap's share: when even that is not available the robot cannot
    // be kept from sliding, and stopping the reference is still the best it can do.
    const Scalar up = std::min(std::max(out.limits.accel_max, Scalar(0)), cfg_.max_acceleration);
    const Scalar brake = -out.limits.accel_min > Scalar(0)
                             ? std::min(-out.limits.accel_min, cfg_.max_acceleration)
                             : cfg_.max_acceleration;
    if (v_want > v_now) v_want = std::min(v_want, v_now + up * dt);
    if (v_want < v_now) v_want = std::max(v_want, v_now - brake * dt);
    const Scalar k_next =
        v0_next > Scalar(1e-9) ? std::min(std::max(v_want / v0_next, Scalar(0)), Scalar(1))
                               : (out.infeasible ? Scalar(0) : Scalar(1));
    tau_ += Scalar(0.5) * (k_ + k_next) * dt;
    k_ = k_next;
    return out;
  }

 private:
  SlopeGovernorConfig<Scalar> cfg_;
  Scalar tau_ = Scalar(0);
  Scalar k_ = Scalar(1);
};

}  // namespace lpv_tracker
