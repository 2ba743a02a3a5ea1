// Odometry-aided inclination filter (issue 15): roll and pitch from the whole specific-force
// vector and the three gyro axes, with the three gyro biases in the state, and the robot's own
// acceleration (own_acceleration.hpp) removed from the specific force before it is fused.
// docs/design.md section 3.11 gives the model; the paper's 2-state filter (eqs. 23-25,
// kalman_pitch_filter.hpp) stays the reference.
//
// Nominal state [u, b]: u the unit vector of the world's "up" (+z) in the body frame (FLU),
// valid in any attitude (no angle wraps, no singularity at +-90 deg or upside down), and b the
// FLU gyro biases [rad/s]. Roll and pitch are outputs: u = (sin theta, cos theta sin phi,
// cos theta cos phi), theta the paper's pitch (positive climbing), phi the ZYX roll.
// Error state (5): d = (d1, d2) the tangent displacement of u [rad] in an orthonormal basis
// E = [e1, e2] across u (e1 x e2 = u), true u = normalised(u + E d), and the bias error db
// [rad/s]; P its 5x5 covariance (upper triangle kept). u's length is no attitude, so it has no
// error coordinate: the previous 6-state form projected its covariance across u every step,
// which this form is by construction.
// Prediction with w = gyro - b over dt (u is fixed in the world, so it turns by -w dt in the
// body): u+ = Rot(a) u, a = -w dt, Rodrigues to O(|a|^5) without trig, and E+ = Rot(a) E
// (transported with u); b+ = b (random walk).
//   F = [[I2, G], [0, I3]], G = dd+/db = -dt E+^T [u]x = dt [e2^T; -e1^T],
//   Q = diag(rate_noise_density^2 dt I2, bias_random_walk^2 dt I3).
// Measurement: y = f - a_own = g u + eta, Cov(eta) = r I, r = accel_noise_std^2 + residual^2,
//   a_own = own_acceleration(v, dv/dt, w, alpha, r): dv/dt and the centripetal terms need the
//   wheel odometry (speed v of the wheel axle), the lever-arm terms only the gyro;
//   residual = aided_residual_std with odometry, unaided_residual_std without (then the
//   robot's acceleration is noise to it). In the basis (e1, e2, u) the innovation
//   nu = y - g u splits into its tangent part E^T nu = g d + E^T eta (fused in units of g:
//   H = [I2, 0], R = r / g^2 I2, one 2x2 inverse) and its part along u, u^T nu = |y| - g to
//   first order, which moves no state but counts in the NIS with the variance
//   g^2 along_variance() + r: NIS = nu^T S^-1 nu of the 3-axis measurement.
// Gate: a measurement whose NIS exceeds innovation_gate (chi-square, 3 dof; without odometry
// unaided_innovation_gate, off by default) is not fused; with odometry that is wheel slip (the
// estimate's `slip` flag). The NIS is computed before anything is changed, so the state is
// never copied. While measurements
// are rejected the filter runs on the gyro alone and the vertical's variance grows by
// fallback_rate_std^2 dt per step, so the gate opens again once the disagreement is within the
// grown uncertainty; after reacquire_time of uninterrupted rejection the vertical's variance is
// raised to reacquire_variance and the next measurement is fused whatever its NIS, so a filter
// that drifted far re-acquires from the accelerometer.
// Without odometry (OdometrySample::valid false, or update(imu, dt)) it is a plain roll/pitch
// filter. Roll and pitch through fast_atan2 (bounded error: 1e-13 rad in double, 4e-7 in float).
// PitchEstimate's Kalman-only fields (innovation, innovation_variance, gain) stay zero: the
// 3-axis innovation and its NIS are innovation() and nis().
// Step rules: pitch_estimator.hpp. noexcept, allocation-free, templated on the scalar (float,
// double: fast_atan2's).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lpv_tracker/fast_atan2.hpp"
#include "lpv_tracker/own_acceleration.hpp"
#include "lpv_tracker/pitch_estimator.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct InclinationFilterConfig {
  Scalar gravity = Scalar(9.81);  ///< |g| [m/s^2]
  /// White rate noise density turning the vertical [rad/s/sqrt(Hz)]: the gyro's (2e-4 for
  /// 0.002 rad/s per sample at 100 Hz) plus the integration and model error.
  Scalar rate_noise_density = Scalar(1e-3);
  Scalar bias_random_walk = Scalar(2e-4);  ///< gyro bias random walk [rad/s/sqrt(s)]
  Scalar accel_noise_std = Scalar(0.15);   ///< accelerometer white noise per axis [m/s^2]
  /// Unmodelled acceleration per axis left after the odometry-aided removal [m/s^2] (vibration,
  /// the lever arm's lag, crease contacts).
  Scalar aided_residual_std = Scalar(0.3);
  /// The own acceleration per axis when no odometry is given [m/s^2]: treated as noise. 5 m/s^2
  /// is a freely moved IMU's (BROAD's fast trials), not a robot's; the filter's accelerometer
  /// time constant is then about 50 s at 100 Hz, the gyro (with its estimated bias) carries it.
  Scalar unaided_residual_std = Scalar(5.0);
  /// NIS gate with odometry: chi2(3, 0.999) = 16.27 (the NIS has 2 dof across u and a
  /// nearly free one along it: conservative); <= 0 disables.
  Scalar innovation_gate = Scalar(16.27);
  /// NIS gate without odometry; <= 0 (the default) disables: a freely moved IMU's own
  /// acceleration is not an outlier but the noise unaided_residual_std stands for, and a gate
  /// throws away the samples that average it out (docs/design.md 3.11, BROAD).
  Scalar unaided_innovation_gate = Scalar(0);
  /// Growth of the vertical's variance while measurements are rejected, as a rate std:
  /// variance += fallback_rate_std^2 dt per step [rad/s/sqrt(Hz)].
  Scalar fallback_rate_std = Scalar(0.02);
  /// After this long with every measurement rejected [s], the vertical's variance is raised to
  /// reacquire_variance so the accelerometer is taken again (+infinity: never).
  Scalar reacquire_time = Scalar(3);
  Scalar reacquire_variance = Scalar(0.25);  ///< [rad^2] (0.5 rad std)
  Scalar initial_roll = Scalar(0);    ///< [rad] (replaced by the accelerometer's if init_from_accel)
  Scalar initial_pitch = Scalar(0);   ///< paper sign theta [rad]
  Vector3<Scalar> initial_bias = Vector3<Scalar>::Zero();  ///< FLU gyro bias [rad/s]
  Scalar p0_angle = Scalar(1e-2);     ///< initial variance of the vertical's direction [rad^2]
  Scalar p0_bias = Scalar(2.5e-3);    ///< initial bias variance per axis [(rad/s)^2]
  bool init_from_accel = true;        ///< first sample: the vertical from its specific force
  Scalar min_specific_force = Scalar(1);  ///< |f| below this is not fused [m/s^2]
  Scalar max_dt = Scalar(1);  ///< a longer step is a time jump: reset (as KalmanPitchConfig) [s]
  Scalar coast_rate_std = Scalar(0.5);  ///< unmeasured rate std over an IMU gap, coast() [rad/s]
  /// A gyro axis beyond this [rad/s] is no measurement (as KalmanPitchConfig::max_rate): the
  /// estimate is kept, status invalid_input. +infinity disables.
  Scalar max_rate = Scalar(100);
  /// The IMU's position in base_link (FLU, axes aligned) [m] and the height of the wheel axle,
  /// whose speed the odometry gives (= the wheel radius) [m]: the lever arm r of
  /// own_acceleration() is imu_position - (0, 0, axle_height).
  Vector3<Scalar> imu_position = Vector3<Scalar>(Scalar(0.10), Scalar(0), Scalar(0.11));
  Scalar axle_height = Scalar(0.075);

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    auto need = [](bool ok, const char* field, const char* why) {
      if (!ok)
        throw std::invalid_argument(std::string("InclinationFilterConfig.") + field + ": " + why);
    };
    auto nonneg = [](const Scalar& v) { return is_finite(v) && v >= Scalar(0); };
    auto pos = [](const Scalar& v) { return is_finite(v) && v > Scalar(0); };
    need(pos(gravity), "gravity", "must be finite and > 0 [m/s^2]");
    need(nonneg(rate_noise_density), "rate_noise_density", "must be finite and >= 0");
    need(nonneg(bias_random_walk), "bias_random_walk", "must be finite and >= 0");
    need(nonneg(accel_noise_std), "accel_noise_std", "must be finite and >= 0 [m/s^2]");
    need(nonneg(aided_residual_std), "aided_residual_std", "must be finite and >= 0 [m/s^2]");
    need(nonneg(unaided_residual_std), "unaided_residual_std", "must be finite and >= 0 [m/s^2]");
    need(accel_noise_std > Scalar(0) || aided_residual_std > Scalar(0), "accel_noise_std",
         "and aided_residual_std: at least one must be > 0");
    need(accel_noise_std > Scalar(0) || unaided_residual_std > Scalar(0), "accel_noise_std",
         "and unaided_residual_std: at least one must be > 0");
    need(is_finite(innovation_gate), "innovation_gate", "must be finite");
    need(is_finite(unaided_innovation_gate), "unaided_innovation_gate", "must be finite");
    need(nonneg(fallback_rate_std), "fallback_rate_std", "must be finite and >= 0 [rad/s]");
    need(reacquire_time > Scalar(0), "reacquire_time", "must be > 0 [s] (+infinity: never)");
    need(pos(reacquire_variance), "reacquire_variance", "must be finite and > 0 [rad^2]");
    need(is_finite(initial_roll), "initial_roll", "must be finite [rad]");
    need(is_finite(initial_pitch), "initial_pitch", "must be finite [rad]");
    need(is_finite(initial_bias.x()) && is_finite(initial_bias.y()) && is_finite(initial_bias.z()),
         "initial_bias", "must be finite [rad/s]");
    need(pos(p0_angle), "p0_angle", "must be finite and > 0 [rad^2]");
    need(pos(p0_bias), "p0_bias", "must be finite and > 0 [(rad/s)^2]");
    need(nonneg(min_specific_force), "min_specific_force", "must be finite and >= 0 [m/s^2]");
    need(max_dt > Scalar(0), "max_dt", "must be > 0 [s] (+infinity disables)");
    need(nonneg(coast_rate_std), "coast_rate_std", "must be finite and >= 0 [rad/s]");
    need(max_rate > Scalar(0), "max_rate", "must be > 0 [rad/s] (+infinity disables)");
    need(is_finite(imu_position.x()) && is_finite(imu_position.y()) && is_finite(imu_position.z()),
         "imu_position", "must be finite [m]");
    need(nonneg(axle_height), "axle_height", "must be finite and >= 0 [m]");
  }
};

template <typename Scalar = double>
class InclinationFilter final : public PitchEstimator<Scalar> {
 public:
  using State = Eigen::Matrix<Scalar, 6, 1>;  ///< [u (up in the body frame), b [rad/s]]
  /// Of [u, b]: u's part across u (E P_dd E^T) plus along_variance() u u^T.
  using Covariance = Eigen::Matrix<Scalar, 6, 6>;
  using ErrorCovariance = Eigen::Matrix<Scalar, 5, 5>;  ///< of (d1, d2 [rad], db [rad/s])
  using TangentBasis = Eigen::Matrix<Scalar, 3, 2>;     ///< E = [e1, e2], e1 x e2 = u

  explicit InclinationFilter(const InclinationFilterConfig<Scalar>& cfg = {}) : cfg_(cfg) {
    cfg_.validate();
    lever_ = cfg_.imu_position - Vector3<Scalar>(Scalar(0), Scalar(0), cfg_.axle_height);
    inv_g_ = Scalar(1) / cfg_.gravity;
    const Scalar inv_g2 = inv_g_ * inv_g_;
    const Scalar a2 = cfg_.accel_noise_std * cfg_.accel_noise_std;
    r_aided_ = (a2 + cfg_.aided_residual_std * cfg_.aided_residual_std) * inv_g2;
    r_unaided_ = (a2 + cfg_.unaided_residual_std * cfg_.unaided_residual_std) * inv_g2;
    inv_s_along_aided_ = Scalar(1) / (along_variance() + r_aided_);
    inv_s_along_unaided_ = Scalar(1) / (along_variance() + r_unaided_);
    reset();
  }

  /// Without odometry: the plain roll/pitch filter.
  PitchEstimate<Scalar> update(const ImuSample<Scalar>& imu, const Scalar& dt) noexcept override {
    return update_with_odometry(imu, OdometrySample<Scalar>{}, dt);
  }

  /// One predict + (aided) update step; rules in pitch_estimator.hpp and the header comment.
  PitchEstimate<Scalar> update_with_odometry(const ImuSample<Scalar>& imu,
                                             const OdometrySample<Scalar>& odo,
                                             const Scalar& dt) noexcept override {
    est_.slip = false;
    if (!initialized_ || (is_finite(dt) && (dt < Scalar(0) || dt > cfg_.max_dt))) {
      const EstimatorStatus st =
          initialized_ ? EstimatorStatus::reset : EstimatorStatus::initialized;
      reset();
      initialize(imu, odo);
      est_.status = st;
      return est_;
    }
    if (!is_finite(dt) || dt == Scalar(0)) {
      est_.status = EstimatorStatus::invalid_dt;
      est_.measurement_used = false;
      return est_;
    }
    const Vector3<Scalar>& gyro = imu.angular_rate;
    if (!rate_usable(gyro)) {
      est_.status = EstimatorStatus::invalid_input;
      est_.measurement_used = false;
      return est_;
    }
    if (dt != dt_) {  // the constants of this spacing (a stream keeps one: computed once)
      dt_ = dt;
      inv_dt_ = Scalar(1) / dt;
      qa_dt_ = cfg_.rate_noise_density * cfg_.rate_noise_density * dt;
      qb_dt_ = cfg_.bias_random_walk * cfg_.bias_random_walk * dt;
    }
    const Vector3<Scalar> w = gyro - b_;
    const bool aided = odo.valid && is_finite(odo.speed);
    own_accel_ = motion(w, odo, aided);
    predict(w, dt);
    bool used = false;
    bool rejected = false;
    if (accelerometer_usable(imu.specific_force, cfg_.min_specific_force)) {
      used = correct(imu.specific_force - own_accel_, aided);
      rejected = !used;
    } else {
      nis_ = Scalar(0);
      innovation_.setZero();
    }
    if (rejected) {  // gyro propagation only, with a growing variance of the vertical
      rejected_time_ += dt;
      const Scalar grow = cfg_.fallback_rate_std * cfg_.fallback_rate_std * dt;
      Scalar target = tangent_variance() + grow;
      if (rejected_time_ >= cfg_.reacquire_time) {  // re-acquire from the accelerometer
        using std::max;
        target = max(target, cfg_.reacquire_variance);
        rejected_time_ = Scalar(0);
        reacquire_ = true;  // the next measurement is fused whatever its NIS
      }
      raise_tangent_variance(target);
    } else if (used) {
      rejected_time_ = Scalar(0);
    }
    normalize();
    if (!finite_state()) {  // an absurd dt or rate overflowed: start again
      reset();
      initialize(imu, odo);
      est_.status = EstimatorStatus::reset;
      return est_;
    }
    publish();
    est_.slip = rejected && aided;
    est_.measurement_used = used;
    est_.status = used ? EstimatorStatus::ok : EstimatorStatus::measurement_rejected;
    return est_;
  }

  /// An IMU dropout of `gap` [s] (ImuSampleTiming::next()): the vertical is held, its variance
  /// grows by (coast_rate_std gap)^2 up to (pi/2)^2 [rad^2], the biases' by
  /// bias_random_walk^2 gap up to p0_bias; the odometry and rate history is dropped (no
  /// derivative across the gap). Ignored before initialisation or for a NaN / non-positive gap.
  void coast(const Scalar& gap) noexcept {
    if (!initialized_ || !(gap > Scalar(0))) return;
    using std::max;
    using std::min;
    const Scalar max_angle_variance = Scalar(2.4674011002723395);  // (pi/2)^2 [rad^2]
    const bool endless = !is_finite(gap);
    const Scalar spread = cfg_.coast_rate_std * gap;
    const Scalar rw = cfg_.bias_random_walk * cfg_.bias_random_walk;
    const Scalar now = tangent_variance();
    raise_tangent_variance(endless ? max_angle_variance
                                   : max(now, min(now + spread * spread, max_angle_variance)));
    for (int i = 2; i < 5; ++i)
      P_(i, i) = max(P_(i, i), endless ? cfg_.p0_bias : min(P_(i, i) + rw * gap, cfg_.p0_bias));
    has_speed_ = false;
    has_rate_ = false;
    publish();
  }

  void reset() noexcept override {
    set_vertical(vertical_from(cfg_.initial_roll, cfg_.initial_pitch));
    b_ = cfg_.initial_bias;
    P_.setZero();  // the strict lower triangle stays zero: only i <= j is ever written
    P_(0, 0) = P_(1, 1) = cfg_.p0_angle;
    P_(2, 2) = P_(3, 3) = P_(4, 4) = cfg_.p0_bias;
    est_ = PitchEstimate<Scalar>{};
    own_accel_.setZero();
    innovation_.setZero();
    nis_ = Scalar(0);
    rejected_time_ = Scalar(0);
    reacquire_ = false;
    has_speed_ = has_rate_ = false;
    publish();
    est_.roll = cfg_.initial_roll;  // exactly as configured (publish() goes through u)
    est_.pitch = cfg_.initial_pitch;
    initialized_ = false;
  }

  const PitchEstimate<Scalar>& estimate() const noexcept override { return est_; }
  const char* name() const noexcept override { return "inclination"; }
  const InclinationFilterConfig<Scalar>& config() const noexcept { return cfg_; }
  bool initialized() const noexcept { return initialized_; }
  /// [u, b]: the vertical and the gyro biases.
  State state() const noexcept {
    State x;
    x << u_, b_;
    return x;
  }
  /// The error state's covariance, both triangles filled.
  ErrorCovariance error_covariance() const noexcept {
    return P_.template selfadjointView<Eigen::Upper>();
  }
  /// The covariance of [u, b] the error state stands for (see Covariance).
  Covariance covariance() const noexcept {
    const ErrorCovariance P = error_covariance();
    const TangentBasis E = tangent_basis();
    Covariance C;
    C.template topLeftCorner<3, 3>() = E * P.template topLeftCorner<2, 2>() * E.transpose() +
                                       along_variance() * (u_ * u_.transpose());
    C.template topRightCorner<3, 3>() = E * P.template topRightCorner<2, 3>();
    C.template bottomLeftCorner<3, 3>() = C.template topRightCorner<3, 3>().transpose();
    C.template bottomRightCorner<3, 3>() = P.template bottomRightCorner<3, 3>();
    return C;
  }
  /// The basis across u the tangent error (d1, d2) is expressed in.
  TangentBasis tangent_basis() const noexcept {
    TangentBasis E;
    E << e1_, e2_;
    return E;
  }
  /// The world's up (+z) in the body frame (FLU), unit.
  Vector3<Scalar> vertical() const noexcept { return u_; }
  Vector3<Scalar> gyro_bias() const noexcept { return b_; }  ///< [rad/s]
  Scalar roll() const noexcept { return est_.roll; }         ///< phi [rad]
  Scalar pitch() const noexcept { return est_.pitch; }       ///< theta, paper sign [rad]
  /// Covariance of (roll, theta) [rad^2], from the vertical's through the output Jacobian
  /// (roll's row is 0 at theta = +-90 deg, where roll is undefined).
  Matrix2<Scalar> angle_covariance() const noexcept {
    const Matrix2<Scalar> JE = output_jacobian() * tangent_basis();
    const Matrix2<Scalar> Pdd = error_covariance().template topLeftCorner<2, 2>();
    return JE * Pdd * JE.transpose();
  }
  /// The own acceleration removed in the last step, body frame [m/s^2].
  const Vector3<Scalar>& own_acceleration_estimate() const noexcept { return own_accel_; }
  /// The last measurement's innovation nu = y - g u [m/s^2] and NIS nu^T S^-1 nu (recorded also
  /// when the gate rejected it; zero when no measurement was formed).
  const Vector3<Scalar>& innovation() const noexcept { return innovation_; }
  Scalar nis() const noexcept { return nis_; }

  /// The variance of u along itself the 3-axis measurement assumes (its NIS counts the
  /// measurement's part along u with the variance g^2 along_variance() + r). 0.1 let a skid's
  /// start through the slip gate on low_friction_ramp (7.5 deg); 1 cost 10 deg on BROAD's fast
  /// translation.
  static Scalar along_variance() noexcept { return Scalar(1e-4); }

  /// Up in the body frame for roll phi and paper pitch theta [rad].
  static Vector3<Scalar> vertical_from(const Scalar& phi, const Scalar& theta) noexcept {
    using std::cos;
    using std::sin;
    const Scalar ct = cos(theta);
    return Vector3<Scalar>(sin(theta), ct * sin(phi), ct * cos(phi));
  }

 private:
  /// The own acceleration at the IMU for this step; updates the speed and rate history.
  Vector3<Scalar> motion(const Vector3<Scalar>& w, const OdometrySample<Scalar>& odo,
                         bool aided) noexcept {
    const Scalar inv_dt = inv_dt_;
    const Vector3<Scalar> alpha = has_rate_ ? Vector3<Scalar>((w - last_rate_) * inv_dt)
                                            : Vector3<Scalar>(Vector3<Scalar>::Zero());
    last_rate_ = w;
    has_rate_ = true;
    Scalar v_mean = Scalar(0), v_dot = Scalar(0);
    if (aided) {
      // the axle's speed: the encoders turn relative to the chassis, whose own pitch rate
      // w_y turns the wheels too (a wheel rolling forward spins about +y)
      const Scalar v = odo.speed + cfg_.axle_height * w.y();
      v_mean = v;
      if (has_speed_) {
        v_dot = (v - last_speed_) * inv_dt;
        v_mean = (v + last_speed_) / Scalar(2);
      }
      last_speed_ = v;
      has_speed_ = true;
    } else {
      has_speed_ = false;
    }
    return own_acceleration(v_mean, v_dot, w, alpha, lever_);
  }

  /// u+ = Rot(a) u, E+ = Rot(a) E with a = -w dt (Rodrigues, sin and 1 - cos to O(|a|^5));
  /// P = F P F^T + Q with F = [[I2, G], [0, I3]], G = dt [e2^T; -e1^T] (of E+).
  void predict(const Vector3<Scalar>& w, const Scalar& dt) noexcept {
    const Vector3<Scalar> a = -dt * w;
    const Scalar t2 = a.squaredNorm();
    // sin t / t and (1 - cos t) / t^2 (multiplications by the reciprocals: no division)
    const Scalar c1 = Scalar(1) - t2 * Scalar(1.0 / 6) * (Scalar(1) - t2 * Scalar(1.0 / 20));
    const Scalar c2 = Scalar(0.5) - t2 * Scalar(1.0 / 24) * (Scalar(1) - t2 * Scalar(1.0 / 30));
    // Rot = I + c1 [a]x + c2 [a]x^2, [a]x^2 = a a^T - t2 I
    const Scalar d = Scalar(1) - c2 * t2;
    const Scalar xy = c2 * a.x() * a.y(), xz = c2 * a.x() * a.z(), yz = c2 * a.y() * a.z();
    const Vector3<Scalar> s = c1 * a;
    Matrix3<Scalar> Rot;
    Rot << d + c2 * a.x() * a.x(), xy - s.z(), xz + s.y(),  //
        xy + s.z(), d + c2 * a.y() * a.y(), yz - s.x(),     //
        xz - s.y(), yz + s.x(), d + c2 * a.z() * a.z();
    const Vector3<Scalar> e1 = Rot * e1_, e2 = Rot * e2_;
    u_ = Rot * u_;
    e1_ = e1;
    e2_ = e2;
    // G's rows g0 = dt e2, g1 = -dt e1; P_db = P(0..1, 2..4) rows p0, p1, P_bb = P(2..4, 2..4).
    const Vector3<Scalar> g0 = dt * e2, g1 = -dt * e1;
    Matrix3<Scalar> Pbb;
    Pbb << P_(2, 2), P_(2, 3), P_(2, 4), P_(2, 3), P_(3, 3), P_(3, 4), P_(2, 4), P_(3, 4), P_(4, 4);
    const Vector3<Scalar> p0(P_(0, 2), P_(0, 3), P_(0, 4)), p1(P_(1, 2), P_(1, 3), P_(1, 4));
    // P_db += G P_bb: the predicted rows q = p + h, h the rows of G P_bb (P_bb symmetric)
    const Vector3<Scalar> q0 = p0 + Pbb * g0, q1 = p1 + Pbb * g1;
    // P_dd += P_db G^T + G P_bd + G P_bb G^T + qa I2: the diagonal g (p + q), the off-diagonal
    // p0 g1 + g0 q1
    P_(0, 0) += g0.dot(p0 + q0) + qa_dt_;
    P_(0, 1) += g1.dot(p0) + g0.dot(q1);
    P_(1, 1) += g1.dot(p1 + q1) + qa_dt_;
    for (int j = 0; j < 3; ++j) {
      P_(0, 2 + j) = q0(j);
      P_(1, 2 + j) = q1(j);
    }
    P_(2, 2) += qb_dt_;
    P_(3, 3) += qb_dt_;
    P_(4, 4) += qb_dt_;
  }

  /// The gravity measurement y = f - a_own [m/s^2], in units of g (z = y / g = u + E d + noise,
  /// H = [I2, 0], R = r I2 with r = Cov(eta) / g^2): NIS first (nothing changed), then, unless
  /// the gate rejects it (false), the update of the tangent error (S = P_dd + r I2: one 2x2
  /// inverse) folded into u and b. Innovation and NIS recorded either way.
  bool correct(const Vector3<Scalar>& y, bool aided) noexcept {
    const Scalar r = aided ? r_aided_ : r_unaided_;
    innovation_ = y - cfg_.gravity * u_;
    // the innovation in the basis (e1, e2, u) [units of g]
    const Scalar n0 = inv_g_ * e1_.dot(innovation_), n1 = inv_g_ * e2_.dot(innovation_);
    const Scalar na = inv_g_ * u_.dot(innovation_);  // along u: moves no state, counts in the NIS
    const Scalar p00 = P_(0, 0), p01 = P_(0, 1), p11 = P_(1, 1);
    const Scalar s00 = p00 + r, s11 = p11 + r;
    const Scalar id = Scalar(1) / (s00 * s11 - p01 * p01);
    const Scalar i00 = id * s11, i01 = -id * p01, i11 = id * s00;    // S^-1
    const Scalar w0 = i00 * n0 + i01 * n1, w1 = i01 * n0 + i11 * n1;  // S^-1 nu_d
    nis_ = n0 * w0 + n1 * w1 + na * na * (aided ? inv_s_along_aided_ : inv_s_along_unaided_);
    if (!is_finite(nis_)) return false;
    const Scalar gate = aided ? cfg_.innovation_gate : cfg_.unaided_innovation_gate;
    if (gate > Scalar(0) && nis_ > gate && !reacquire_) return false;
    reacquire_ = false;
    // L = P_:d (5x2, rows l_i = (P_i0, P_i1)), K = L S^-1 (rows m_i), dx = K nu_d,
    // P -= K L^T: for the tangent rows P_d: - P_dd S^-1 P_d: = r S^-1 P_d: (rows r m),
    // for the bias block P_bb -= K_b L_b^T (upper triangle)
    Scalar m0[5], m1[5];
    const Scalar l0[5] = {p00, p01, P_(0, 2), P_(0, 3), P_(0, 4)};
    const Scalar l1[5] = {p01, p11, P_(1, 2), P_(1, 3), P_(1, 4)};
    for (int i = 0; i < 5; ++i) {
      m0[i] = i00 * l0[i] + i01 * l1[i];
      m1[i] = i01 * l0[i] + i11 * l1[i];
    }
    for (int j = 0; j < 5; ++j) P_(0, j) = r * m0[j];
    for (int j = 1; j < 5; ++j) P_(1, j) = r * m1[j];
    for (int j = 2; j < 5; ++j)
      for (int i = 2; i <= j; ++i) P_(i, j) -= m0[i] * l0[j] + m1[i] * l1[j];
    // the tangent correction d = L_d S^-1 nu_d = nu_d - r S^-1 nu_d (L_d = S - r I2) [rad]
    u_ += (n0 - r * w0) * e1_ + (n1 - r * w1) * e2_;
    for (int j = 0; j < 3; ++j) b_(j) += m0[2 + j] * n0 + m1[2 + j] * n1;
    return true;
  }

  void initialize(const ImuSample<Scalar>& imu, const OdometrySample<Scalar>& odo) noexcept {
    initialized_ = true;
    const Vector3<Scalar>& f = imu.specific_force;
    const bool usable = accelerometer_usable(f, cfg_.min_specific_force);
    if (usable && cfg_.init_from_accel) {  // the robot is taken to be at rest
      set_vertical(f.normalized());
      const Scalar r = odo.valid ? r_aided_ : r_unaided_;
      P_(0, 0) = P_(1, 1) = r;  // Cov(eta) / g^2 [rad^2]
      P_(0, 1) = Scalar(0);
      est_.measurement_used = true;
    }
    const Vector3<Scalar>& gyro = imu.angular_rate;
    if (rate_usable(gyro)) {
      last_rate_ = gyro - b_;
      has_rate_ = true;
      if (odo.valid && is_finite(odo.speed)) {
        last_speed_ = odo.speed + cfg_.axle_height * last_rate_.y();
        has_speed_ = true;
      }
    }
    publish();
    if (!(usable && cfg_.init_from_accel)) {
      est_.roll = cfg_.initial_roll;
      est_.pitch = cfg_.initial_pitch;
    }
  }

  /// Every axis finite and within max_rate (a sum catches a NaN that maxCoeff may skip).
  bool rate_usable(const Vector3<Scalar>& gyro) const noexcept {
    return gyro.cwiseAbs().maxCoeff() <= cfg_.max_rate && is_finite(gyro.sum());
  }

  /// u = up (unit) and a fresh basis across it: e1 from the body axis least aligned with u.
  void set_vertical(const Vector3<Scalar>& up) noexcept {
    using std::abs;
    u_ = up;
    const Scalar ax = abs(u_.x()), ay = abs(u_.y()), az = abs(u_.z());
    const Vector3<Scalar> axis = ax <= ay && ax <= az ? Vector3<Scalar>::UnitX()
                                 : ay <= az           ? Vector3<Scalar>::UnitY()
                                                      : Vector3<Scalar>::UnitZ();
    e1_ = (axis - u_ * u_.dot(axis)).normalized();
    e2_ = u_.cross(e1_);
  }

  /// u back to unit length and E re-orthonormalised across it (Gram-Schmidt of e1, e2 = u x e1:
  /// to first order the transport of E with the correction). 1/sqrt(1 + d) by its series to d^3
  /// (error 0.27 d^4: 3e-13 for a 0.03 rad correction, d = 1e-3; one Newton step left 4e-7); a
  /// far-off length is renormalised exactly.
  void normalize() noexcept {
    using std::sqrt;
    Vector3<Scalar> u = u_, e1 = e1_;  // locals: no store-to-load round trips through members
    const Scalar n2 = u.squaredNorm();
    const Scalar d = n2 - Scalar(1);
    if (d > Scalar(-0.01) && d < Scalar(0.01))
      u *= inv_sqrt_near_one(d);
    else if (n2 > Scalar(0) && is_finite(n2))
      u /= sqrt(n2);
    e1 -= u * u.dot(e1);
    const Scalar m2 = e1.squaredNorm();
    const Scalar dm = m2 - Scalar(1);
    if (dm > Scalar(-0.01) && dm < Scalar(0.01)) {
      e1 *= inv_sqrt_near_one(dm);
    } else if (m2 > Scalar(1e-6) && is_finite(m2)) {
      e1 /= sqrt(m2);
    } else if (is_finite(n2)) {  // e1 collapsed onto u (a correction of ~90 deg): a new basis
      set_vertical(u);
      return;
    }
    u_ = u;
    e1_ = e1;
    e2_ = u.cross(e1);
  }

  /// 1 / sqrt(1 + d) for |d| < 0.01: 1 - d/2 + 3 d^2/8 - 5 d^3/16.
  static Scalar inv_sqrt_near_one(const Scalar& d) noexcept {
    return Scalar(1) + d * (Scalar(-0.5) + d * (Scalar(0.375) - d * Scalar(0.3125)));
  }

  /// The vertical's variance across itself: half the trace of the tangent part [rad^2].
  Scalar tangent_variance() const noexcept { return (P_(0, 0) + P_(1, 1)) / Scalar(2); }

  /// Adds (target - tangent_variance()) I2 to the tangent covariance if positive.
  void raise_tangent_variance(const Scalar& target) noexcept {
    const Scalar add = target - tangent_variance();
    if (!(add > Scalar(0))) return;
    P_(0, 0) += add;
    P_(1, 1) += add;
  }

  /// d(roll, theta)/du at the current u (unit).
  Eigen::Matrix<Scalar, 2, 3> output_jacobian() const noexcept {
    using std::max;
    using std::sqrt;
    const Vector3<Scalar>& u = u_;
    const Scalar rho2 = max(u.y() * u.y() + u.z() * u.z(), Scalar(1e-12));
    const Scalar rho = sqrt(rho2);
    Eigen::Matrix<Scalar, 2, 3> J;
    J << Scalar(0), u.z() / rho2, -u.y() / rho2, rho, -u.x() * u.y() / rho, -u.x() * u.z() / rho;
    return J;
  }

  /// One check of everything the step wrote (a NaN or an infinity anywhere makes the sum
  /// non-finite; e2 = u x e1 is finite with them): free on the good path.
  bool finite_state() const noexcept {
    return is_finite(u_.sum() + e1_.sum() + b_.sum() + P_.sum());
  }

  /// Roll and pitch with fast_atan2 (fast_atan2.hpp: within 1e-13 rad of atan2 in double,
  /// 4e-7 in float; float and double only), the bias and the covariance of (theta, bias).
  void publish() noexcept {
    using std::sqrt;
    const Vector3<Scalar>& u = u_;
    const Scalar rho = sqrt(u.y() * u.y() + u.z() * u.z());
    est_.roll = fast_atan2(u.y(), u.z());
    est_.pitch = fast_atan2(u.x(), rho);
    est_.bias = -b_.y();  // paper-sign pitch-rate bias = -FLU y bias
    // (theta, -b_y): d theta/du = jt = (rho, -u_x u_y / rho, -u_x u_z / rho), across u, so
    // var(theta) = c^T P_dd c with c = E^T jt = (e1_x, e2_x) / rho (u unit, e1 and e2 across it:
    // e^T jt = e_x rho + e_x u_x^2 / rho)
    const Scalar inv = rho > Scalar(1e-9) ? Scalar(1) / rho : Scalar(0);
    const Scalar c0 = e1_.x() * inv, c1 = e2_.x() * inv;
    const Scalar pt = c0 * c0 * P_(0, 0) + Scalar(2) * c0 * c1 * P_(0, 1) + c1 * c1 * P_(1, 1);
    const Scalar ptb = -(c0 * P_(0, 3) + c1 * P_(1, 3));
    est_.covariance << pt, ptb, ptb, P_(3, 3);
  }

  InclinationFilterConfig<Scalar> cfg_;
  Vector3<Scalar> lever_ = Vector3<Scalar>::Zero();
  Scalar inv_g_ = Scalar(1);  ///< 1 / gravity [s^2/m]
  /// Cov(eta) / g^2 per axis: the measurement's noise in units of g [rad^2]
  Scalar r_aided_ = Scalar(0), r_unaided_ = Scalar(0);
  Scalar inv_s_along_aided_ = Scalar(0), inv_s_along_unaided_ = Scalar(0);  ///< 1 / S along u
  /// The step's constants for the last sample spacing dt_ [s]: 1 / dt, the two process noises
  Scalar dt_ = Scalar(0), inv_dt_ = Scalar(0), qa_dt_ = Scalar(0), qb_dt_ = Scalar(0);
  Vector3<Scalar> u_ = Vector3<Scalar>::UnitZ();   ///< up in the body frame, unit
  Vector3<Scalar> e1_ = Vector3<Scalar>::UnitX();  ///< tangent basis across u
  Vector3<Scalar> e2_ = Vector3<Scalar>::UnitY();  ///< u x e1
  Vector3<Scalar> b_ = Vector3<Scalar>::Zero();    ///< FLU gyro biases [rad/s]
  ErrorCovariance P_ = ErrorCovariance::Zero();    ///< upper triangle; the lower stays zero
  PitchEstimate<Scalar> est_;
  Vector3<Scalar> own_accel_ = Vector3<Scalar>::Zero();
  Vector3<Scalar> innovation_ = Vector3<Scalar>::Zero();
  Scalar nis_ = Scalar(0);
  Scalar rejected_time_ = Scalar(0);  ///< uninterrupted rejection so far [s]
  bool reacquire_ = false;            ///< the next measurement bypasses the gate
  Vector3<Scalar> last_rate_ = Vector3<Scalar>::Zero();
  Scalar last_speed_ = Scalar(0);
  bool has_rate_ = false;
  bool has_speed_ = false;
  bool initialized_ = false;
};

}  // namespace lpv_tracker
