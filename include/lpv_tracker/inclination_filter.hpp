// Odometry-aided inclination filter (issue 15): roll and pitch from the whole specific-force
// vector and the three gyro axes, with the three gyro biases in the state, and the robot's own
// acceleration (own_acceleration.hpp) removed from the specific force before it is fused.
// docs/design.md section 3.11 gives the model; the paper's 2-state filter (eqs. 23-25,
// kalman_pitch_filter.hpp) stays the reference.
//
// State x = [phi, beta, b_x, b_y, b_z]: ZYX roll phi and pitch beta of the body (FLU) [rad] and
// the FLU gyro biases [rad/s]. beta is the FLU rotation about y, positive nose *down*, so the
// paper's pitch is theta = -beta (positive when climbing); published as such.
// Prediction (Euler kinematics with w = gyro - b, rectangle rule over dt):
//   phi'  = w_x + tan(beta) (sin(phi) w_y + cos(phi) w_z)
//   beta' = cos(phi) w_y - sin(phi) w_z,        b' = 0 (random walk)
// Measurement (gravity in the body frame, g = |g|):
//   y = f - a_own = g [-sin(beta), sin(phi) cos(beta), cos(phi) cos(beta)] + eta,
//   a_own = own_acceleration(v, dv/dt, w, alpha, r): dv/dt and the centripetal terms need the
//   wheel odometry (speed v of the wheel axle), the lever-arm terms only the gyro;
//   Cov(eta) = (accel_noise_std^2 + residual^2) I, residual = aided_residual_std with odometry,
//   unaided_residual_std without (then the robot's acceleration is noise to it).
// Gate: a measurement whose NIS = nu^T S^-1 nu exceeds innovation_gate (chi-square, 3 dof) is
// not fused; with odometry that is wheel slip (the estimate's `slip` flag). While measurements
// are rejected the filter runs on the gyro alone and the roll/pitch variances grow by
// fallback_rate_std^2 dt per step, so the gate opens again once the disagreement is within the
// grown uncertainty. Without odometry (OdometrySample::valid false, or update(imu, dt)) it is a
// plain roll/pitch filter. Step rules: pitch_estimator.hpp. noexcept, allocation-free,
// templated on the scalar.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lpv_tracker/own_acceleration.hpp"
#include "lpv_tracker/pitch_estimator.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct InclinationFilterConfig {
  Scalar gravity = Scalar(9.81);  ///< |g| [m/s^2]
  /// White rate noise density driving roll and pitch [rad/s/sqrt(Hz)]: the gyro's (2e-4 for
  /// 0.002 rad/s per sample at 100 Hz) plus the integration and model error.
  Scalar rate_noise_density = Scalar(1e-3);
  Scalar bias_random_walk = Scalar(2e-4);  ///< gyro bias random walk [rad/s/sqrt(s)]
  Scalar accel_noise_std = Scalar(0.15);   ///< accelerometer white noise per axis [m/s^2]
  /// Unmodelled acceleration per axis left after the odometry-aided removal [m/s^2] (vibration,
  /// the lever arm's lag, crease contacts).
  Scalar aided_residual_std = Scalar(0.3);
  /// The robot's own acceleration per axis when no odometry is given [m/s^2].
  Scalar unaided_residual_std = Scalar(1.0);
  /// NIS gate (3 dof): chi2(3, 0.999) = 16.27; <= 0 disables.
  Scalar innovation_gate = Scalar(16.27);
  /// Roll/pitch variance growth while measurements are rejected [rad/s/sqrt(s)... as a rate
  /// std: variance += fallback_rate_std^2 dt].
  Scalar fallback_rate_std = Scalar(0.05);
  Scalar initial_roll = Scalar(0);    ///< [rad] (replaced by the accelerometer's if init_from_accel)
  Scalar initial_pitch = Scalar(0);   ///< paper sign theta [rad]
  Vector3<Scalar> initial_bias = Vector3<Scalar>::Zero();  ///< FLU gyro bias [rad/s]
  Scalar p0_angle = Scalar(1e-2);     ///< initial roll and pitch variance [rad^2]
  Scalar p0_bias = Scalar(2.5e-3);    ///< initial bias variance per axis [(rad/s)^2]
  bool init_from_accel = true;        ///< first sample: roll and pitch from its specific force
  Scalar min_specific_force = Scalar(1);  ///< |f| below this is not fused [m/s^2]
  Scalar max_dt = Scalar(1);  ///< a longer step is a time jump: reset (as KalmanPitchConfig) [s]
  Scalar coast_rate_std = Scalar(0.5);  ///< unmeasured rate std over an IMU gap, coast() [rad/s]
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
    need(nonneg(fallback_rate_std), "fallback_rate_std", "must be finite and >= 0 [rad/s]");
    need(is_finite(initial_roll), "initial_roll", "must be finite [rad]");
    need(is_finite(initial_pitch), "initial_pitch", "must be finite [rad]");
    need(is_finite(initial_bias.x()) && is_finite(initial_bias.y()) && is_finite(initial_bias.z()),
         "initial_bias", "must be finite [rad/s]");
    need(pos(p0_angle), "p0_angle", "must be finite and > 0 [rad^2]");
    need(pos(p0_bias), "p0_bias", "must be finite and > 0 [(rad/s)^2]");
    need(nonneg(min_specific_force), "min_specific_force", "must be finite and >= 0 [m/s^2]");
    need(max_dt > Scalar(0), "max_dt", "must be > 0 [s] (+infinity disables)");
    need(nonneg(coast_rate_std), "coast_rate_std", "must be finite and >= 0 [rad/s]");
    need(is_finite(imu_position.x()) && is_finite(imu_position.y()) && is_finite(imu_position.z()),
         "imu_position", "must be finite [m]");
    need(nonneg(axle_height), "axle_height", "must be finite and >= 0 [m]");
  }
};

template <typename Scalar = double>
class InclinationFilter final : public PitchEstimator<Scalar> {
 public:
  using State = Eigen::Matrix<Scalar, 5, 1>;
  using Covariance = Eigen::Matrix<Scalar, 5, 5>;

  explicit InclinationFilter(const InclinationFilterConfig<Scalar>& cfg = {}) : cfg_(cfg) {
    cfg_.validate();
    lever_ = cfg_.imu_position - Vector3<Scalar>(Scalar(0), Scalar(0), cfg_.axle_height);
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
    if (!is_finite(gyro.x()) || !is_finite(gyro.y()) || !is_finite(gyro.z())) {
      est_.status = EstimatorStatus::invalid_input;
      est_.measurement_used = false;
      return est_;
    }
    const Vector3<Scalar> w = gyro - x_.template tail<3>();
    const bool aided = odo.valid && is_finite(odo.speed);
    own_accel_ = motion(w, odo, aided, dt);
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
    if (rejected) {  // gyro propagation only, with growing roll/pitch variance
      const Scalar grow = cfg_.fallback_rate_std * cfg_.fallback_rate_std * dt;
      P_(0, 0) += grow;
      P_(1, 1) += grow;
    }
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

  /// An IMU dropout of `gap` [s] (ImuSampleTiming::next()): roll and pitch are held, their
  /// variances grow by (coast_rate_std gap)^2 up to (pi/2)^2, the biases' by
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
    for (int i = 0; i < 2; ++i)
      P_(i, i) = max(P_(i, i), endless ? max_angle_variance
                                       : min(P_(i, i) + spread * spread, max_angle_variance));
    for (int i = 2; i < 5; ++i)
      P_(i, i) = max(P_(i, i), endless ? cfg_.p0_bias : min(P_(i, i) + rw * gap, cfg_.p0_bias));
    has_speed_ = false;
    has_rate_ = false;
    publish();
  }

  void reset() noexcept override {
    x_ << cfg_.initial_roll, -cfg_.initial_pitch, cfg_.initial_bias;
    P_.setZero();
    P_(0, 0) = P_(1, 1) = cfg_.p0_angle;
    P_(2, 2) = P_(3, 3) = P_(4, 4) = cfg_.p0_bias;
    est_ = PitchEstimate<Scalar>{};
    own_accel_.setZero();
    innovation_.setZero();
    S_.setZero();
    nis_ = Scalar(0);
    has_speed_ = has_rate_ = false;
    publish();
    initialized_ = false;
  }

  const PitchEstimate<Scalar>& estimate() const noexcept override { return est_; }
  const char* name() const noexcept override { return "inclination"; }
  const InclinationFilterConfig<Scalar>& config() const noexcept { return cfg_; }
  const State& state() const noexcept { return x_; }
  const Covariance& covariance() const noexcept { return P_; }
  bool initialized() const noexcept { return initialized_; }
  Scalar roll() const noexcept { return x_(0); }              ///< phi [rad]
  Scalar pitch() const noexcept { return -x_(1); }            ///< theta, paper sign [rad]
  /// Covariance of (roll, theta) [rad^2].
  Matrix2<Scalar> angle_covariance() const noexcept {
    Matrix2<Scalar> c;
    c << P_(0, 0), -P_(0, 1), -P_(0, 1), P_(1, 1);
    return c;
  }
  /// The own acceleration removed in the last step, body frame [m/s^2].
  const Vector3<Scalar>& own_acceleration_estimate() const noexcept { return own_accel_; }
  /// The last measurement's innovation nu [m/s^2], its covariance S and NIS nu^T S^-1 nu
  /// (recorded also when the gate rejected it; zero when no measurement was formed).
  const Vector3<Scalar>& innovation() const noexcept { return innovation_; }
  const Matrix3<Scalar>& innovation_covariance() const noexcept { return S_; }
  Scalar nis() const noexcept { return nis_; }

 private:
  /// The own acceleration at the IMU for this step; updates the speed and rate history.
  Vector3<Scalar> motion(const Vector3<Scalar>& w, const OdometrySample<Scalar>& odo, bool aided,
                         const Scalar& dt) noexcept {
    const Vector3<Scalar> alpha = has_rate_ ? Vector3<Scalar>((w - last_rate_) / dt)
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
        v_dot = (v - last_speed_) / dt;
        v_mean = (v + last_speed_) / Scalar(2);
      }
      last_speed_ = v;
      has_speed_ = true;
    } else {
      has_speed_ = false;
    }
    return own_acceleration(v_mean, v_dot, w, alpha, lever_);
  }

  /// Euler-kinematics prediction with the bias-corrected rate w [rad/s] over dt [s].
  void predict(const Vector3<Scalar>& w, const Scalar& dt) noexcept {
    using std::cos;
    using std::sin;
    using std::tan;
    const Scalar sp = sin(x_(0)), cp = cos(x_(0));
    const Scalar cb = cos(x_(1)), tb = tan(x_(1));
    const Scalar a = sp * w.y() + cp * w.z();  // sin(phi) w_y + cos(phi) w_z
    const Scalar c = cp * w.y() - sp * w.z();  // beta'
    // F = I + dt A; only the first two rows of A are non-zero.
    Eigen::Matrix<Scalar, 2, 5> Ft;
    Ft << Scalar(1) + dt * tb * c, dt * a / (cb * cb), -dt, -dt * sp * tb, -dt * cp * tb,
        -dt * a, Scalar(1), Scalar(0), -dt * cp, dt * sp;
    x_(0) += dt * (w.x() + tb * a);
    x_(1) += dt * c;
    // P = F P F^T + Q, with F's last three rows the identity.
    const Eigen::Matrix<Scalar, 2, 5> FP = Ft * P_;
    const Matrix2<Scalar> top = FP * Ft.transpose();
    P_.template topLeftCorner<2, 2>() = top;
    P_.template topRightCorner<2, 3>() = FP.template rightCols<3>();
    P_.template bottomLeftCorner<3, 2>() = FP.template rightCols<3>().transpose();
    const Scalar qa = cfg_.rate_noise_density * cfg_.rate_noise_density * dt;
    const Scalar qb = cfg_.bias_random_walk * cfg_.bias_random_walk * dt;
    P_(0, 0) += qa;
    P_(1, 1) += qa;
    P_(2, 2) += qb;
    P_(3, 3) += qb;
    P_(4, 4) += qb;
    const Scalar off = (P_(0, 1) + P_(1, 0)) / Scalar(2);
    P_(0, 1) = P_(1, 0) = off;
  }

  /// The gravity measurement y = f - a_own [m/s^2]; false (state untouched) when the gate
  /// rejects it. The innovation, S and NIS are recorded either way.
  bool correct(const Vector3<Scalar>& y, bool aided) noexcept {
    using std::cos;
    using std::sin;
    const Scalar g = cfg_.gravity;
    const Scalar sp = sin(x_(0)), cp = cos(x_(0));
    const Scalar sb = sin(x_(1)), cb = cos(x_(1));
    const Vector3<Scalar> h(-g * sb, g * sp * cb, g * cp * cb);
    Matrix32<Scalar> H;  // d h / d (phi, beta); the bias columns are zero
    H << Scalar(0), -g * cb, g * cp * cb, -g * sp * sb, -g * sp * cb, -g * cp * sb;
    const Scalar res = aided ? cfg_.aided_residual_std : cfg_.unaided_residual_std;
    const Scalar r = cfg_.accel_noise_std * cfg_.accel_noise_std + res * res;
    const Eigen::Matrix<Scalar, 5, 3> PHt = P_.template leftCols<2>() * H.transpose();
    S_ = H * PHt.template topRows<2>();
    S_(0, 0) += r;
    S_(1, 1) += r;
    S_(2, 2) += r;
    const Matrix3<Scalar> Sinv = S_.inverse();
    innovation_ = y - h;
    nis_ = innovation_.dot(Sinv * innovation_);
    est_.innovation = accelerometer_pitch(y) + x_(1);  // theta from y minus the predicted theta
    est_.innovation_variance = P_(1, 1) + r / (g * g);
    if (!is_finite(nis_)) return false;
    if (cfg_.innovation_gate > Scalar(0) && nis_ > cfg_.innovation_gate) return false;
    const Eigen::Matrix<Scalar, 5, 3> K = PHt * Sinv;
    x_ += K * innovation_;
    P_ -= K * PHt.transpose();
    P_ = ((P_ + P_.transpose()) / Scalar(2)).eval();
    est_.gain << -K(1, 0), -K(3, 0);  // x-axis gains of (theta, paper bias), for the record
    return true;
  }

  void initialize(const ImuSample<Scalar>& imu, const OdometrySample<Scalar>& odo) noexcept {
    using std::atan2;
    using std::sqrt;
    initialized_ = true;
    const Vector3<Scalar>& f = imu.specific_force;
    const bool usable = accelerometer_usable(f, cfg_.min_specific_force);
    if (usable && cfg_.init_from_accel) {  // the robot is taken to be at rest
      x_(0) = atan2(f.y(), f.z());
      x_(1) = atan2(-f.x(), sqrt(f.y() * f.y() + f.z() * f.z()));
      const Scalar res = odo.valid ? cfg_.aided_residual_std : cfg_.unaided_residual_std;
      const Scalar r = cfg_.accel_noise_std * cfg_.accel_noise_std + res * res;
      P_(0, 0) = P_(1, 1) = r / (cfg_.gravity * cfg_.gravity);
      est_.measurement_used = true;
    }
    const Vector3<Scalar>& gyro = imu.angular_rate;
    if (is_finite(gyro.x()) && is_finite(gyro.y()) && is_finite(gyro.z())) {
      last_rate_ = gyro - x_.template tail<3>();
      has_rate_ = true;
      if (odo.valid && is_finite(odo.speed)) {
        last_speed_ = odo.speed + cfg_.axle_height * last_rate_.y();
        has_speed_ = true;
      }
    }
    publish();
  }

  bool finite_state() const noexcept {
    return x_.allFinite() && P_.allFinite() && est_.gain.allFinite() &&
           is_finite(est_.innovation) && is_finite(est_.innovation_variance);
  }

  void publish() noexcept {
    est_.roll = x_(0);
    est_.pitch = -x_(1);
    est_.bias = -x_(3);  // paper-sign pitch-rate bias = -FLU y bias
    est_.covariance << P_(1, 1), P_(1, 3), P_(3, 1), P_(3, 3);  // (theta, -b_y): signs cancel
  }

  InclinationFilterConfig<Scalar> cfg_;
  Vector3<Scalar> lever_ = Vector3<Scalar>::Zero();
  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
  PitchEstimate<Scalar> est_;
  Vector3<Scalar> own_accel_ = Vector3<Scalar>::Zero();
  Vector3<Scalar> innovation_ = Vector3<Scalar>::Zero();
  Matrix3<Scalar> S_ = Matrix3<Scalar>::Zero();
  Scalar nis_ = Scalar(0);
  Vector3<Scalar> last_rate_ = Vector3<Scalar>::Zero();
  Scalar last_speed_ = Scalar(0);
  bool has_rate_ = false;
  bool has_speed_ = false;
  bool initialized_ = false;
};

}  // namespace lpv_tracker
