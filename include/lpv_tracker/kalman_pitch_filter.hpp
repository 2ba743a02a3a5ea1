// Two-state Kalman filter fusing gyro and accelerometer pitch, eqs. (23)-(25):
//   x = [theta, b_g],  x_k = F x_{k-1} + G omega,  F = [[1, -Ts], [0, 1]],  G = [Ts, 0]^T,
//   y_k = H x_k + eta_a,  H = [1, 0],  y_k = theta_a of eq. (21)   (x_k, not x_{k-1}),
//   Q = q diag(Ts^2 / 2, Ts),  R = Var(eta_a).
// (The paper's eq. (24) measures x_{k-1}; docs/design.md section 3.8 states the fix.)
// omega is the paper's pitch rate = -angular_rate.y() (FLU); b_g is its bias [rad/s].
// Templated all the way (float, double, ceres::Jet): every constant is written Scalar(...).
// Covariance update P - h h^T / S (the Joseph form for the optimal gain, written for the scalar
// measurement); P is kept exactly symmetric.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "lpv_tracker/fast_atan2.hpp"
#include "lpv_tracker/pitch_estimator.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct KalmanPitchConfig {
  Scalar q = Scalar(0.01);  ///< eq. (25) tuning parameter q (paper: 0.01)
  /// eq. (25) R = Var(eta_a) [rad^2]. Default (0.02 rad)^2: about 0.2 m/s^2 of accelerometer
  /// noise (plus vibration) per axis at g = 9.81 m/s^2.
  Scalar r = Scalar(4e-4);
  Scalar initial_pitch = Scalar(0);   ///< [rad] (replaced by theta_a if init_pitch_from_accel)
  Scalar initial_bias = Scalar(0);    ///< [rad/s]
  Scalar p0_pitch = Scalar(1e-2);     ///< initial pitch variance [rad^2] (R if init from accel)
  Scalar p0_bias = Scalar(2.5e-3);    ///< initial bias variance [(rad/s)^2], i.e. 0.05 rad/s sigma
  bool init_pitch_from_accel = true;  ///< first sample: theta = theta_a, P00 = R
  Scalar min_specific_force = Scalar(1);  ///< |a| below this is rejected [m/s^2]
  /// Innovation gate on the normalised innovation squared nu^2 / S; <= 0 disables (default,
  /// as the paper). A typical value is 9 (3 sigma) or chi2(1, 0.999) = 10.83.
  Scalar innovation_gate = Scalar(0);
  /// A step longer than this [s] is a time jump (a clock switch, a stale stamp): the filter
  /// resets and re-initialises, as for dt < 0. Predicting across it would blow P up and wreck
  /// the bias (the Joseph update loses positive definiteness). +infinity disables.
  Scalar max_dt = Scalar(1);
  /// Standard deviation of the unmeasured pitch rate during an IMU dropout, for coast()
  /// [rad/s] (0.5: driving onto a 30 deg ramp in about a second).
  Scalar coast_pitch_rate_std = Scalar(0.5);
  /// theta_a of eq. (21) with fast_atan2 (fast_atan2.hpp: error at most 4e-7 rad in float,
  /// 1e-13 rad in double) instead of std::atan2; float and double only (an AD scalar keeps
  /// std::atan2). Off by default: the paper reproduction keeps std::atan2's bits.
  bool fast_atan2 = false;
  /// A pitch rate beyond this [rad/s] is no measurement (a corrupted sample; beyond every MEMS
  /// gyro's full scale, 4000 deg/s = 70 rad/s at most): estimate kept, status invalid_input.
  /// +infinity disables.
  Scalar max_rate = Scalar(100);

  void validate() const {
    auto need = [](bool ok, const char* field, const char* why) {
      if (!ok) throw std::invalid_argument(std::string("KalmanPitchConfig.") + field + ": " + why);
    };
    need(is_finite(q) && q >= Scalar(0), "q", "must be finite and >= 0");
    need(is_finite(r) && r > Scalar(0), "r", "must be finite and > 0 [rad^2]");
    need(is_finite(initial_pitch), "initial_pitch", "must be finite [rad]");
    need(is_finite(initial_bias), "initial_bias", "must be finite [rad/s]");
    need(is_finite(p0_pitch) && p0_pitch > Scalar(0), "p0_pitch", "must be finite and > 0");
    need(is_finite(p0_bias) && p0_bias > Scalar(0), "p0_bias", "must be finite and > 0");
    need(is_finite(min_specific_force) && min_specific_force >= Scalar(0), "min_specific_force",
         "must be finite and >= 0 [m/s^2]");
    need(is_finite(innovation_gate), "innovation_gate", "must be finite");
    need(max_dt > Scalar(0), "max_dt", "must be > 0 [s] (+infinity disables)");
    need(is_finite(coast_pitch_rate_std) && coast_pitch_rate_std >= Scalar(0),
         "coast_pitch_rate_std", "must be finite and >= 0 [rad/s]");
    need(max_rate > Scalar(0), "max_rate", "must be > 0 [rad/s] (+infinity disables)");
  }
};

template <typename Scalar = double>
class KalmanPitchFilter final : public PitchEstimator<Scalar> {
 public:
  using State = Vector2<Scalar>;
  using Covariance = Matrix2<Scalar>;

  explicit KalmanPitchFilter(const KalmanPitchConfig<Scalar>& cfg = {}) : cfg_(cfg) {
    cfg_.validate();
    reset();
  }

  /// One predict (eq. 23) + update (eq. 24) step; rules in pitch_estimator.hpp.
  /// The good path (initialised, 0 < dt <= max_dt, a usable accelerometer sample, a finite
  /// result) is written out in scalars for this 2x2 case and checked once, by one isfinite of
  /// the sum of its results; anything else is left untouched and redone by checked_update(),
  /// which sorts out every rule. Both give the same bits on the good path.
  /// Inlined where called directly (the checked path is out of line); through the interface it
  /// is an ordinary virtual call.
  [[gnu::always_inline]] inline PitchEstimate<Scalar> update(const ImuSample<Scalar>& imu,
                                                             const Scalar& dt) noexcept override {
    if (!initialized_ || !(dt > Scalar(0)) || !(dt <= cfg_.max_dt))  // also NaN
      return checked_update(imu, dt);
    const Vector3<Scalar>& a = imu.specific_force;
    const Scalar a2 = a.squaredNorm();
    if (!(a2 >= cfg_.min_specific_force * cfg_.min_specific_force))
      return checked_update(imu, dt);  // rejected: weak or NaN (an infinite one: below)
    // theta_a of eq. (21) first: only the sample is live across the atan2 call.
    const Scalar theta_a = measured_pitch(a);
    // eq. (23), as predict().
    const Scalar w = paper_pitch_rate(imu);
    using std::abs;
    if (!(abs(w) <= cfg_.max_rate)) return checked_update(imu, dt);  // absurd, or NaN
    const Scalar th = est_.pitch + dt * (w - est_.bias), b = est_.bias;
    const Scalar p01 = est_.covariance(0, 1), p11 = est_.covariance(1, 1);
    const Scalar c01 = p01 - dt * p11;
    const Scalar c00 = est_.covariance(0, 0) - dt * (p01 + c01) + cfg_.q * dt * dt / Scalar(2);
    const Scalar c11 = p11 + cfg_.q * dt;
    // eq. (24), as correct().
    const Scalar S = c00 + cfg_.r;
    const Scalar nu = theta_a - th;
    const Vector2<Scalar> K = Vector2<Scalar>(c00, c01) / S;  // one packed division
    const Scalar k0 = K(0), k1 = K(1);
    if (cfg_.innovation_gate > Scalar(0) && nu * nu > cfg_.innovation_gate * S)
      return checked_update(imu, dt);
    const Scalar th_new = th + k0 * nu, b_new = b + k1 * nu;
    const Scalar n00 = cfg_.r * k0, n01 = cfg_.r * k1, n11 = c11 - k1 * c01;
    // One check of everything (a tree: short dependency chains). The state and S finite imply
    // nu, k0 and k1 finite (n00 = R k0, n01 = R k1; a non-finite th or nu makes th_new
    // non-finite); a2 stands for the sample (an infinite one can give a finite atan2).
    if (!is_finite(((th_new + b_new) + (n00 + n01)) + ((n11 + S) + a2)))
      return checked_update(imu, dt);  // a non-finite input, an overflow, or a sum overflow
    // The state (est_ holds it) and the returned copy, both from the registers: reading est_
    // back right after its scalar stores would stall on store forwarding (about 10 ns a step).
    fill_ok(est_, th_new, b_new, n00, n01, n11, nu, S, k0, k1);
    PitchEstimate<Scalar> out;  // roll 0 and slip false, as in est_ (this filter sets neither)
    fill_ok(out, th_new, b_new, n00, n01, n11, nu, S, k0, k1);
    return out;
  }

  /// eq. (23): x = F x + G omega, P = F P F^T + Q with Q = q diag(Ts^2/2, Ts) of eq. (25).
  /// omega: paper-sign pitch rate [rad/s]; dt = Ts [s] > 0 (not checked here). The state is
  /// held in the estimate: estimate() shows the prediction at once (its status stays update()'s).
  void predict(const Scalar& omega, const Scalar& dt) noexcept {
    est_.pitch = est_.pitch + dt * (omega - est_.bias);
    // F P F^T + Q written out for F = [[1, -dt], [0, 1]] (P symmetric).
    Covariance& P = est_.covariance;
    const Scalar p00 = P(0, 0), p01 = P(0, 1), p11 = P(1, 1);
    const Scalar p01_new = p01 - dt * p11;
    P(0, 0) = p00 - dt * (p01 + p01_new) + cfg_.q * dt * dt / Scalar(2);
    P(0, 1) = p01_new;
    P(1, 0) = p01_new;
    P(1, 1) = p11 + cfg_.q * dt;
  }

  /// An IMU dropout: `gap` [s] passed with no sample (ImuSampleTiming::next() gives it). No
  /// rate was measured, so the pitch is held, its variance grows by (coast_pitch_rate_std *
  /// gap)^2 up to (pi/2)^2 (nothing is known beyond that), and the bias variance by q * gap
  /// (eq. 25) up to p0_bias (what was known before any data). The pitch-bias covariance is kept:
  /// the bias acts only on measured rates. Any gap leaves P finite and positive definite (unlike
  /// predicting across it); a NaN or non-positive gap, or a filter not yet initialised, is
  /// ignored.
  void coast(const Scalar& gap) noexcept {
    if (!initialized_ || !(gap > Scalar(0))) return;  // also NaN
    using std::max;
    using std::min;
    const Scalar max_pitch_variance = Scalar(2.4674011002723395);  // (pi/2)^2 [rad^2]
    const Scalar spread = cfg_.coast_pitch_rate_std * gap;         // [rad]
    const bool endless = !is_finite(gap);                          // +inf: nothing is known
    Covariance& P = est_.covariance;
    P(0, 0) = max(P(0, 0), endless ? max_pitch_variance
                                   : min(P(0, 0) + spread * spread, max_pitch_variance));
    P(1, 1) = max(P(1, 1), endless ? cfg_.p0_bias : min(P(1, 1) + cfg_.q * gap, cfg_.p0_bias));
  }

  /// eq. (24) measurement update with theta_a [rad]. Returns false (state untouched) if theta_a
  /// is non-finite or fails the innovation gate; the innovation, S and gain are recorded anyway.
  bool correct(const Scalar& theta_a) noexcept {
    Covariance& P = est_.covariance;
    const Scalar S = P(0, 0) + cfg_.r;
    const Scalar nu = theta_a - est_.pitch;
    const Vector2<Scalar> K = P.col(0) / S;
    est_.innovation = nu;
    est_.innovation_variance = S;
    est_.gain = K;
    if (!is_finite(theta_a)) return false;
    if (cfg_.innovation_gate > Scalar(0) && nu * nu > cfg_.innovation_gate * S) return false;
    est_.pitch += K(0) * nu;
    est_.bias += K(1) * nu;
    // A scalar measurement with the optimal gain: the Joseph form (I - K H) P (I - K H)^T +
    // K R K^T equals P - h h^T / S, h = P H^T = S K, which is written out as P00 = R k0,
    // P01 = R k1, P11 = P11 - k1 P01 (P stays exactly symmetric and P00 > 0).
    const Scalar k0 = K(0), k1 = K(1);
    const Scalar p11 = P(1, 1) - k1 * P(0, 1);
    P(0, 0) = cfg_.r * k0;
    P(0, 1) = cfg_.r * k1;
    P(1, 0) = P(0, 1);
    P(1, 1) = p11;
    return true;
  }

  void reset() noexcept override {
    est_ = PitchEstimate<Scalar>{};
    est_.pitch = cfg_.initial_pitch;
    est_.bias = cfg_.initial_bias;
    est_.covariance(0, 0) = cfg_.p0_pitch;
    est_.covariance(1, 1) = cfg_.p0_bias;
    initialized_ = false;
  }

  /// Overrides the state and covariance (e.g. for tests or a warm start); marks initialised.
  void set_state(const State& x, const Covariance& P) noexcept {
    est_.pitch = x(0);
    est_.bias = x(1);
    est_.covariance = P;
    symmetrise();
    initialized_ = true;
  }

  const PitchEstimate<Scalar>& estimate() const noexcept override { return est_; }
  const char* name() const noexcept override { return "kalman"; }
  /// x = (theta, b_g) [rad, rad/s] (held in the estimate: estimate().pitch, .bias).
  State state() const noexcept { return State(est_.pitch, est_.bias); }
  /// P of x (estimate().covariance).
  const Covariance& covariance() const noexcept { return est_.covariance; }
  const KalmanPitchConfig<Scalar>& config() const noexcept { return cfg_; }
  /// New process noise q and measurement variance R [rad^2] of eq. (25) from the next step on;
  /// the state and covariance are kept. Validates first (std::invalid_argument, nothing changed).
  void set_noise(const Scalar& q, const Scalar& r) {
    KalmanPitchConfig<Scalar> c = cfg_;
    c.q = q;
    c.r = r;
    c.validate();
    cfg_ = c;
  }
  bool initialized() const noexcept { return initialized_; }

 private:
  /// update() with every rule checked in turn (the good path gives the same bits). Out of line:
  /// the good path stays small enough to be inlined (not cold: GCC then sizes the caller's loop
  /// for size).
  [[gnu::noinline]] PitchEstimate<Scalar> checked_update(const ImuSample<Scalar>& imu,
                                                         const Scalar& dt) noexcept {
    if (!initialized_ || (is_finite(dt) && (dt < Scalar(0) || dt > cfg_.max_dt))) {
      const EstimatorStatus st =
          initialized_ ? EstimatorStatus::reset : EstimatorStatus::initialized;
      reset();
      initialize(imu);
      est_.status = st;
      return est_;
    }
    if (!is_finite(dt) || dt == Scalar(0)) {
      est_.status = EstimatorStatus::invalid_dt;
      est_.measurement_used = false;
      return est_;
    }
    const Scalar w = paper_pitch_rate(imu);
    using std::abs;
    if (!(abs(w) <= cfg_.max_rate)) {  // non-finite, or beyond any gyro's range
      est_.status = EstimatorStatus::invalid_input;
      est_.measurement_used = false;
      return est_;
    }
    predict(w, dt);
    bool used = false;
    if (accelerometer_usable(imu.specific_force, cfg_.min_specific_force))
      used = correct(measured_pitch(imu.specific_force));
    else
      est_.innovation = est_.innovation_variance = Scalar(0), est_.gain.setZero();
    if (!finite_state()) {  // a huge dt or rate overflowed: nothing is known, start again
      reset();
      initialize(imu);
      est_.status = EstimatorStatus::reset;
      return est_;
    }
    est_.measurement_used = used;
    est_.status = used ? EstimatorStatus::ok : EstimatorStatus::measurement_rejected;
    return est_;
  }


  /// The good path's estimate, written from the registers. Always inlined: left out of line
  /// (GCC did so for float), the caller read the returned copy back with 16-byte loads of this
  /// function's 4-byte stores, a store-forwarding stall of about a third of the float step.
  [[gnu::always_inline]] static inline void fill_ok(PitchEstimate<Scalar>& e, const Scalar& pitch,
                                                    const Scalar& bias, const Scalar& p00,
                                                    const Scalar& p01, const Scalar& p11,
                                                    const Scalar& nu, const Scalar& S,
                                                    const Scalar& k0, const Scalar& k1) noexcept {
    e.pitch = pitch;
    e.bias = bias;
    e.covariance(0, 0) = p00;
    e.covariance(0, 1) = p01;
    e.covariance(1, 0) = p01;
    e.covariance(1, 1) = p11;
    e.innovation = nu;
    e.innovation_variance = S;
    e.gain(0) = k0;
    e.gain(1) = k1;
    e.measurement_used = true;
    e.status = EstimatorStatus::ok;
  }

  void initialize(const ImuSample<Scalar>& imu) noexcept {
    initialized_ = true;
    const bool usable = accelerometer_usable(imu.specific_force, cfg_.min_specific_force);
    if (usable && cfg_.init_pitch_from_accel) {
      est_.pitch = measured_pitch(imu.specific_force);
      est_.covariance(0, 0) = cfg_.r;
      est_.measurement_used = true;
    } else if (usable) {
      est_.measurement_used = correct(measured_pitch(imu.specific_force));
    }
  }

  /// theta_a of eq. (21) [rad], with fast_atan2 if configured.
  Scalar measured_pitch(const Vector3<Scalar>& a) const noexcept {
    if constexpr (std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value) {
      if (cfg_.fast_atan2) {
        using std::sqrt;
        return lpv_tracker::fast_atan2(a.x(), sqrt(a.y() * a.y() + a.z() * a.z()));
      }
    }
    return accelerometer_pitch(a);
  }

  bool finite_state() const noexcept {
    const Covariance& P = est_.covariance;
    return is_finite(est_.pitch) && is_finite(est_.bias) && is_finite(P(0, 0)) &&
           is_finite(P(0, 1)) && is_finite(P(1, 1)) && is_finite(est_.innovation) &&
           is_finite(est_.innovation_variance) && is_finite(est_.gain(0)) &&
           is_finite(est_.gain(1));
  }

  void symmetrise() noexcept {
    Covariance& P = est_.covariance;
    const Scalar off = (P(0, 1) + P(1, 0)) / Scalar(2);
    P(0, 1) = off;
    P(1, 0) = off;
  }

  KalmanPitchConfig<Scalar> cfg_;
  /// The filter's state x = (pitch, bias) and P = covariance, with the last step's innovation,
  /// S, gain and status: the estimate is the state (no copy to publish).
  PitchEstimate<Scalar> est_;
  bool initialized_ = false;
};

}  // namespace lpv_tracker
