// Trajectory-tracking controllers behind one interface: the LPV controller of the paper
// (eq. 8 with K(p) = K0 + p K1), the nonlinear controller of Klancar et al. 2005 (docs/design.md
// section 4) and a fixed-gain linear controller. All use the tilt-compensated feedforward of
// eq. (11) ("all controllers have the nonlinear portion modified to include (11)").
//
// Control law shape, eq. (8) with [v_v; v_omega] = -K e:
//   v = v_r cos(e3) + K.row(0) e,   omega = omega_r + K.row(1) e.
// Tilt modes (tilt_compensation.hpp):
//   feedforward_only: v_r = v_r0 / cos(theta_hat) in the feedforward and as p / in the gains;
//   whole_command:    the flat-ground law with v_r = v_r0 (p = v_r0), then v /= cos(theta_hat);
//   off:              v_r = v_r0.
// compute() returns the yaw rate psi' of eq. (8) as omega; compute_body_rate() converts it to
// the body z rate the motors turn, omega_z = psi' cos(theta_hat) / cos(phi_hat) (body_rate.hpp),
// the identity on flat ground.
// compute() is noexcept, allocation-free and never returns NaN: a non-finite input gives a zero
// command and the invalid_input flag (ControlFlag, control_status.hpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/body_rate.hpp"
#include "lpv_tracker/control_status.hpp"
#include "lpv_tracker/gain_schedule.hpp"
#include "lpv_tracker/tilt_compensation.hpp"
#include "lpv_tracker/tracking_error.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct ControlResult {
  Command<Scalar> command{};                        ///< (v [m/s], omega [rad/s])
  Vector3<Scalar> error = Vector3<Scalar>::Zero();  ///< (e1 [m], e2 [m], e3 [rad]), eq. (6)
  Scalar v_r = Scalar(0);  ///< compensated feedforward speed, eq. (11) [m/s] (v_r0 if mode off)
  Scalar p = Scalar(0);    ///< scheduling parameter actually used [m/s]
  /// Yaw rate psi' of eq. (8) [rad/s]; command.omega equals it unless compute_body_rate()
  /// converted it to the body z rate.
  Scalar yaw_rate = Scalar(0);
  ControlFlags status{};  ///< control_status.hpp; empty = ok

  bool ok() const noexcept { return status.empty(); }
  bool valid() const noexcept { return !status.has(ControlFlag::invalid_input); }
  bool has(ControlFlag flag) const noexcept { return status.has(flag); }
};

template <typename Scalar = double>
class TrackingController {
 public:
  virtual ~TrackingController() = default;
  /// One control step: robot pose, reference sample (x_r, y_r, psi_r, v_r0, omega_r) and the
  /// estimated inclination theta_hat [rad] (positive when climbing).
  virtual ControlResult<Scalar> compute(const Pose2<Scalar>& pose,
                                        const ReferenceSample<Scalar>& reference,
                                        const Scalar& theta_hat) const noexcept = 0;
  virtual const char* name() const noexcept = 0;

  /// compute() with the command's omega as the body z rate: omega_z = psi' cos(theta_hat) /
  /// cos(phi_hat) (body_rate.hpp), phi_hat = the estimated roll [rad] (+ = left side up; 0 when
  /// the estimator gives none). Both angles are clamped at tilt_config().max_tilt. Unchanged
  /// when tilt_config().body_rate is false or the tilt mode is off; a non-finite phi_hat then
  /// gives the zero command and invalid_input like any other bad input.
  ControlResult<Scalar> compute_body_rate(const Pose2<Scalar>& pose,
                                          const ReferenceSample<Scalar>& reference,
                                          const Scalar& theta_hat,
                                          const Scalar& phi_hat) const noexcept {
    ControlResult<Scalar> r = compute(pose, reference, theta_hat);
    if (!r.valid() || !tilt_.body_rate || tilt_.mode == TiltCompensationMode::off) return r;
    const Scalar omega_z = body_rate_from_yaw_rate(
        r.yaw_rate, clamp_tilt(theta_hat, tilt_.max_tilt), clamp_tilt(phi_hat, tilt_.max_tilt));
    if (!is_finite(phi_hat) || !is_finite(omega_z)) {
      ControlResult<Scalar> bad;
      bad.status = ControlFlag::invalid_input;
      return bad;
    }
    r.command.omega = omega_z;
    return r;
  }

  const TiltCompensationConfig<Scalar>& tilt_config() const noexcept { return tilt_; }
  /// Switches the tilt compensation of eq. (11) between steps (runtime tuning).
  void set_tilt_mode(TiltCompensationMode mode) noexcept { tilt_.mode = mode; }

 protected:
  explicit TrackingController(const TiltCompensationConfig<Scalar>& tilt) : tilt_(tilt) {
    tilt_.validate();
  }
  TrackingController(const TrackingController&) = default;
  TrackingController& operator=(const TrackingController&) = default;

  /// Shared front end: input check, error eq. (6), tilt compensation eq. (11).
  struct Prepared {
    Vector3<Scalar> e;
    TiltCompensation<Scalar> tilt;
    Scalar v_law;      ///< feedforward speed the law uses (v_r, or v_r0 in whole_command)
    Scalar out_scale;  ///< factor applied to the law's v (1/cos theta in whole_command, else 1)
    bool valid;
  };

  Prepared prepare(const Pose2<Scalar>& pose, const ReferenceSample<Scalar>& ref,
                   const Scalar& theta_hat) const noexcept {
    Prepared pr;
    pr.e = Vector3<Scalar>::Zero();
    pr.v_law = Scalar(0);
    pr.out_scale = Scalar(1);
    const bool theta_ok = tilt_.mode == TiltCompensationMode::off || is_finite(theta_hat);
    pr.valid = theta_ok && is_finite(pose.x) && is_finite(pose.y) && is_finite(pose.psi) &&
               is_finite(ref.x) && is_finite(ref.y) && is_finite(ref.psi) && is_finite(ref.v_r0) &&
               is_finite(ref.omega_r);
    if (!pr.valid) return pr;
    pr.e = tracking_error(pose, ref);
    // Field by field: GCC copies the 13 bytes of a TiltCompensation<float> as two overlapping
    // 8-byte moves, whose misaligned load stalls on store forwarding (a third of a float step).
    const TiltCompensation<Scalar> tilt = compensate_tilt(ref.v_r0, theta_hat, tilt_);
    pr.tilt.v_r = tilt.v_r;
    pr.tilt.scale = tilt.scale;
    pr.tilt.theta_used = tilt.theta_used;
    pr.tilt.clamped = tilt.clamped;
    if (tilt_.mode == TiltCompensationMode::whole_command) {
      pr.v_law = ref.v_r0;
      pr.out_scale = pr.tilt.scale;
    } else {
      pr.v_law = pr.tilt.v_r;
    }
    return pr;
  }

  /// Packs the result; any non-finite output (e.g. from absurd gains, or v_r0 / cos(theta_hat)
  /// overflowing) becomes invalid_input.
  static ControlResult<Scalar> finish(const Prepared& pr, const Scalar& v, const Scalar& omega,
                                      const Scalar& p, bool p_clamped) noexcept {
    ControlResult<Scalar> r;
    if (!pr.valid || !is_finite(v) || !is_finite(omega) || !is_finite(pr.tilt.v_r)) {
      r.status = ControlFlag::invalid_input;
      return r;
    }
    r.command.v = v;
    r.command.omega = omega;
    r.yaw_rate = omega;
    r.error = pr.e;
    r.v_r = pr.tilt.v_r;
    r.p = p;
    r.status.set(ControlFlag::parameter_clamped, p_clamped);
    r.status.set(ControlFlag::tilt_clamped, pr.tilt.clamped);
    return r;
  }

  TiltCompensationConfig<Scalar> tilt_;
};

/// The paper's LPV controller: eq. (8) with K(p) = K0 + p K1 and p = v_r (eq. 11); with a
/// slope-aware schedule K(v_r0, cos theta_hat) = K0 + v_r0 K1 + cos(theta_hat) K2 (theta_hat
/// after the max_tilt clamp; cos = 1 in tilt mode off). ControlResult::p reports v_r0 then.
template <typename Scalar = double>
class LpvController final : public TrackingController<Scalar> {
  using Base = TrackingController<Scalar>;

 public:
  explicit LpvController(const GainSchedule<Scalar>& schedule = {},
                         const TiltCompensationConfig<Scalar>& tilt = {})
      : Base(tilt), schedule_(schedule) {
    schedule_.validate();
  }

  /// The paper's configuration (tilt mode feedforward_only, a one-parameter schedule) takes a
  /// good path: the step first, then one all_finite() of v, omega, v_r and theta_hat. That
  /// catches every non-finite input: x, y and psi of the pose and the reference reach e of
  /// eq. (6) (sin, cos and wrap_angle of a non-finite angle are NaN), every e_i enters v and
  /// omega through a finite gain (0 * inf is NaN), v_r0 reaches v_r and omega_r omega; only
  /// theta_hat is clamped to a finite value, so it is tested itself (test
  /// ControllerTest.EveryNonFiniteInputIsCaughtInEveryMode). Any other configuration, and a
  /// step that fails the check, is (re)done by checked_compute(), which tests the inputs
  /// first; both give the same bits on the good path (test LpvGoodPathIsBitIdenticalToItsParts).
  /// Inlined where called directly (the checked path is out of line); through the interface
  /// it is an ordinary virtual call.
  [[gnu::always_inline]] inline ControlResult<Scalar> compute(
      const Pose2<Scalar>& pose, const ReferenceSample<Scalar>& ref,
      const Scalar& theta_hat) const noexcept override {
    using std::cos;
    if (this->tilt_.mode != TiltCompensationMode::feedforward_only || schedule_.slope_aware)
      return checked_compute(pose, ref, theta_hat);
    // The libm calls first (cos theta_hat, sincos psi in tracking_error, cos e3): little is
    // live across them, so little is spilled around them; e3 is wrapped once.
    const TiltCompensation<Scalar> tilt = compensate_tilt(ref.v_r0, theta_hat, this->tilt_);
    const Vector3<Scalar> e = tracking_error(pose, ref);  // eq. (6)
    const Scalar cos_e3 = cos(e(2));
    const ScheduledGain<Scalar> g = schedule_.at(tilt.v_r);  // p = v_r of eq. (11)
    const Scalar v = tilt.v_r * cos_e3 + g.K.row(0).dot(e);  // eq. (8)
    const Scalar omega = ref.omega_r + g.K.row(1).dot(e);    // eq. (8)
    // compensate_tilt() takes a non-finite theta_hat as 0: it is checked here.
    if (!all_finite(v, omega, tilt.v_r, theta_hat)) return checked_compute(pose, ref, theta_hat);
    ControlResult<Scalar> r;
    r.command.v = v;
    r.command.omega = omega;
    r.yaw_rate = omega;
    r.error = e;
    r.v_r = tilt.v_r;
    r.p = g.p_used;
    r.status.set(ControlFlag::parameter_clamped, g.clamped);
    r.status.set(ControlFlag::tilt_clamped, tilt.clamped);
    return r;
  }

  const char* name() const noexcept override { return "lpv"; }
  const GainSchedule<Scalar>& schedule() const noexcept { return schedule_; }

 private:
  /// compute() with every rule checked in turn (the inputs first, then the outputs); every
  /// tilt mode and schedule. Out of line: the good path stays small enough to be inlined.
  [[gnu::noinline]] ControlResult<Scalar> checked_compute(const Pose2<Scalar>& pose,
                                                          const ReferenceSample<Scalar>& ref,
                                                          const Scalar& theta_hat) const noexcept {
    using std::cos;
    const typename Base::Prepared pr = this->prepare(pose, ref, theta_hat);
    if (!pr.valid) return Base::finish(pr, Scalar(0), Scalar(0), Scalar(0), false);
    // A slope-aware schedule is evaluated at (v_r0, cos(theta_hat)) (docs/design.md 3.10).
    const ScheduledGain<Scalar> g = schedule_.slope_aware
                                        ? schedule_.at(ref.v_r0, Scalar(1) / pr.tilt.scale)
                                        : schedule_.at(pr.v_law);
    const Scalar v = pr.out_scale * (pr.v_law * cos(pr.e(2)) + g.K.row(0).dot(pr.e));  // eq. (8)
    const Scalar omega = ref.omega_r + g.K.row(1).dot(pr.e);                           // eq. (8)
    return Base::finish(pr, v, omega, g.p_used, g.clamped);
  }

  GainSchedule<Scalar> schedule_;
};

template <typename Scalar = double>
struct NonlinearControllerConfig {
  Scalar g = Scalar(40);      ///< gain g (> 0) [1/m^2], paper: 40
  Scalar zeta = Scalar(0.6);  ///< damping zeta (> 0), paper: 0.6

  void validate() const {
    if (!is_finite(g) || !(g > Scalar(0)))
      throw std::invalid_argument("NonlinearControllerConfig.g: must be finite and > 0");
    if (!is_finite(zeta) || !(zeta > Scalar(0)))
      throw std::invalid_argument("NonlinearControllerConfig.zeta: must be finite and > 0");
  }
};

/// Klancar et al. 2005 (= RAMSETE): v = v_r cos e3 + k1 e1,
/// omega = omega_r + k2 v_r sinc(e3) e2 + k3 e3, k1 = k3 = 2 zeta sqrt(omega_r^2 + g v_r^2),
/// k2 = g. p reports v_r (nothing is scheduled or clamped).
template <typename Scalar = double>
class NonlinearController final : public TrackingController<Scalar> {
  using Base = TrackingController<Scalar>;

 public:
  explicit NonlinearController(const NonlinearControllerConfig<Scalar>& cfg = {},
                               const TiltCompensationConfig<Scalar>& tilt = {})
      : Base(tilt), cfg_(cfg) {
    cfg_.validate();
  }

  ControlResult<Scalar> compute(const Pose2<Scalar>& pose, const ReferenceSample<Scalar>& ref,
                                const Scalar& theta_hat) const noexcept override {
    using std::cos;
    using std::sqrt;
    const typename Base::Prepared pr = this->prepare(pose, ref, theta_hat);
    if (!pr.valid) return Base::finish(pr, Scalar(0), Scalar(0), Scalar(0), false);
    const Scalar vr = pr.v_law;
    const Scalar k = Scalar(2) * cfg_.zeta * sqrt(ref.omega_r * ref.omega_r + cfg_.g * vr * vr);
    const Scalar v = pr.out_scale * (vr * cos(pr.e(2)) + k * pr.e(0));
    const Scalar omega = ref.omega_r + cfg_.g * vr * sinc(pr.e(2)) * pr.e(1) + k * pr.e(2);
    return Base::finish(pr, v, omega, vr, false);
  }

  const char* name() const noexcept override { return "nonlinear"; }
  const NonlinearControllerConfig<Scalar>& config() const noexcept { return cfg_; }

 private:
  NonlinearControllerConfig<Scalar> cfg_;
};

/// Fixed-gain linear controller (Forte et al. 2018): eq. (8) with one gain K designed for a
/// single operating point. p reports v_r (nothing is scheduled or clamped).
template <typename Scalar = double>
class LinearController final : public TrackingController<Scalar> {
  using Base = TrackingController<Scalar>;

 public:
  explicit LinearController(const Matrix23<Scalar>& K,
                            const TiltCompensationConfig<Scalar>& tilt = {})
      : Base(tilt), K_(K) {
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j)
        if (!is_finite(K_(i, j)))
          throw std::invalid_argument("LinearController.K(" + std::to_string(i) + "," +
                                      std::to_string(j) + "): must be finite");
  }

  ControlResult<Scalar> compute(const Pose2<Scalar>& pose, const ReferenceSample<Scalar>& ref,
                                const Scalar& theta_hat) const noexcept override {
    using std::cos;
    const typename Base::Prepared pr = this->prepare(pose, ref, theta_hat);
    if (!pr.valid) return Base::finish(pr, Scalar(0), Scalar(0), Scalar(0), false);
    const Scalar v = pr.out_scale * (pr.v_law * cos(pr.e(2)) + K_.row(0).dot(pr.e));  // eq. (8)
    const Scalar omega = ref.omega_r + K_.row(1).dot(pr.e);                           // eq. (8)
    return Base::finish(pr, v, omega, pr.v_law, false);
  }

  const char* name() const noexcept override { return "linear"; }
  const Matrix23<Scalar>& gain() const noexcept { return K_; }

 private:
  Matrix23<Scalar> K_;
};

}  // namespace lpv_tracker
