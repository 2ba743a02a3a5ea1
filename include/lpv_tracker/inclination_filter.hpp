// Odometry-aided inclination filter (issue 15): roll and pitch from the whole specific-force
// vector and the three gyro axes, with the three gyro biases in the state, and the robot's own
// acceleration (own_acceleration.hpp) removed from the specific force before it is fused.
// docs/design.md section 3.11 gives the model; the paper's 2-state filter (eqs. 23-25,
// kalman_pitch_filter.hpp) stays the reference.
//
// State x = [u, b]: u the unit vector of the world's "up" (+z) in the body frame (FLU), valid
// in any attitude (no angle wraps, no singularity at +-90 deg or upside down), and b the FLU
// gyro biases [rad/s]. Roll and pitch are outputs: u = (sin theta, cos theta sin phi,
// cos theta cos phi), theta the paper's pitch (positive climbing), phi the ZYX roll.
// Prediction with w = gyro - b over dt (u is fixed in the world, so it turns by -w dt in the
// body): u+ = Rot(a) u, a = -w dt, Rodrigues to O(|a|^5) without trig; b+ = b (random walk).
//   F = [[Rot(a), -dt [u]x], [0, I]],  Q = diag(rate_noise_density^2 dt (I - u u^T),
//   bias_random_walk^2 dt I).
// Measurement (linear): y = f - a_own = g u + eta, H = [g I, 0],
//   a_own = own_acceleration(v, dv/dt, w, alpha, r): dv/dt and the centripetal terms need the
//   wheel odometry (speed v of the wheel axle), the lever-arm terms only the gyro;
//   Cov(eta) = (accel_noise_std^2 + residual^2) I, residual = aided_residual_std with odometry,
//   unaided_residual_std without (then the robot's acceleration is noise to it).
//   Fused as three sequential scalar updates (R is diagonal, so this is the joint update); the
//   sum of their normalised squared innovations is the NIS nu^T S^-1 nu of the joint one.
// Gate: a measurement whose NIS exceeds innovation_gate (chi-square, 3 dof; without odometry
// unaided_innovation_gate, off by default) is not fused; with odometry that is wheel slip (the
// estimate's `slip` flag). While measurements are rejected the
// filter runs on the gyro alone and the vertical's variance grows by fallback_rate_std^2 dt per
// step, so the gate opens again once the disagreement is within the grown uncertainty; after
// reacquire_time of uninterrupted rejection the vertical's variance is raised to
// reacquire_variance and the next measurement is fused whatever its NIS, so a filter that
// drifted far re-acquires from the accelerometer.
// Without odometry (OdometrySample::valid false, or update(imu, dt)) it is a plain roll/pitch
// filter. Step rules: pitch_estimator.hpp. noexcept, allocation-free, templated on the scalar.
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
    need(is_finite(imu_position.x()) && is_finite(imu_position.y()) && is_finite(imu_position.z()),
         "imu_position", "must be finite [m]");
    need(nonneg(axle_height), "axle_height", "must be finite and >= 0 [m]");
  }
};

template <typename Scalar = double>
class InclinationFilter final : public PitchEstimator<Scalar> {
 public:
  using State = Eigen::Matrix<Scalar, 6, 1>;  ///< [u (up in the body frame), b [rad/s]]
  using Covariance = Eigen::Matrix<Scalar, 6, 6>;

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
    for (int i = 3; i < 6; ++i)
      P_(i, i) = max(P_(i, i), endless ? cfg_.p0_bias : min(P_(i, i) + rw * gap, cfg_.p0_bias));
    has_speed_ = false;
    has_rate_ = false;
    publish();
  }

  void reset() noexcept override {
    x_.template head<3>() = vertical_from(cfg_.initial_roll, cfg_.initial_pitch);
    x_.template tail<3>() = cfg_.initial_bias;
    P_.setZero();
    P_(0, 0) = P_(1, 1) = P_(2, 2) = cfg_.p0_angle;
    P_(3, 3) = P_(4, 4) = P_(5, 5) = cfg_.p0_bias;
    constrain_covariance();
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
  const State& state() const noexcept { return x_; }
  const Covariance& covariance() const noexcept { return P_; }
  bool initialized() const noexcept { return initialized_; }
  /// The world's up (+z) in the body frame (FLU), unit.
  Vector3<Scalar> vertical() const noexcept { return x_.template head<3>(); }
  Vector3<Scalar> gyro_bias() const noexcept { return x_.template tail<3>(); }  ///< [rad/s]
  Scalar roll() const noexcept { return est_.roll; }    ///< phi [rad]
  Scalar pitch() const noexcept { return est_.pitch; }  ///< theta, paper sign [rad]
  /// Covariance of (roll, theta) [rad^2], from the vertical's through the output Jacobian
  /// (roll's row is 0 at theta = +-90 deg, where roll is undefined).
  Matrix2<Scalar> angle_covariance() const noexcept {
    const Eigen::Matrix<Scalar, 2, 3> J = output_jacobian();
    return J * P_.template topLeftCorner<3, 3>() * J.transpose();
  }
  /// The own acceleration removed in the last step, body frame [m/s^2].
  const Vector3<Scalar>& own_acceleration_estimate() const noexcept { return own_accel_; }
  /// The last measurement's innovation nu = y - g u [m/s^2] and NIS nu^T S^-1 nu (recorded also
  /// when the gate rejected it; zero when no measurement was formed).
  const Vector3<Scalar>& innovation() const noexcept { return innovation_; }
  Scalar nis() const noexcept { return nis_; }

  /// Up in the body frame for roll phi and paper pitch theta [rad].
  static Vector3<Scalar> vertical_from(const Scalar& phi, const Scalar& theta) noexcept {
    using std::cos;
    using std::sin;
    const Scalar ct = cos(theta);
    return Vector3<Scalar>(sin(theta), ct * sin(phi), ct * cos(phi));
  }

 private:
  /// The own acceleration at the IMU for this step; updates the speed and rate history.
  Vector3<Scalar> motion(const Vector3<Scalar>& w, const OdometrySample<Scalar>& odo, bool aided,
                         const Scalar& dt) noexcept {
    const Scalar inv_dt = Scalar(1) / dt;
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

  /// u+ = Rot(a) u with a = -w dt (Rodrigues, sin and 1 - cos to O(|a|^5)); P = F P F^T + Q.
  void predict(const Vector3<Scalar>& w, const Scalar& dt) noexcept {
    const Vector3<Scalar> a = -dt * w;
    const Scalar t2 = a.squaredNorm();
    const Scalar c1 = Scalar(1) - t2 / Scalar(6) * (Scalar(1) - t2 / Scalar(20));  // sin t / t
    const Scalar c2 = Scalar(0.5) - t2 / Scalar(24) * (Scalar(1) - t2 / Scalar(30));  // (1-cos)/t^2
    Matrix3<Scalar> A;  // [a]x
    A << Scalar(0), -a.z(), a.y(), a.z(), Scalar(0), -a.x(), -a.y(), a.x(), Scalar(0);
    const Matrix3<Scalar> Rot = Matrix3<Scalar>::Identity() + c1 * A + c2 * (A * A);
    const Vector3<Scalar> u = x_.template head<3>();
    Matrix3<Scalar> B;  // d u+ / d b = -dt [u]x (to first order in dt)
    B << Scalar(0), dt * u.z(), -dt * u.y(), -dt * u.z(), Scalar(0), dt * u.x(), dt * u.y(),
        -dt * u.x(), Scalar(0);
    x_.template head<3>() = Rot * u;
    // F = [[Rot, B], [0, I]]: only the vertical's rows change.
    Eigen::Matrix<Scalar, 3, 6> M;
    M << Rot, B;
    const Eigen::Matrix<Scalar, 3, 6> MP = M * P_;
    P_.template topLeftCorner<3, 3>() = MP * M.transpose();
    P_.template topRightCorner<3, 3>() = MP.template rightCols<3>();
    P_.template bottomLeftCorner<3, 3>() = MP.template rightCols<3>().transpose();
    const Scalar qa = cfg_.rate_noise_density * cfg_.rate_noise_density * dt;
    const Scalar qb = cfg_.bias_random_walk * cfg_.bias_random_walk * dt;
    const Vector3<Scalar> un = x_.template head<3>();
    P_.template topLeftCorner<3, 3>() +=
        qa * (Matrix3<Scalar>::Identity() - un * un.transpose());  // rate noise turns u only
    P_(3, 3) += qb;
    P_(4, 4) += qb;
    P_(5, 5) += qb;
  }

  /// The gravity measurement y = f - a_own [m/s^2], three sequential scalar updates on a copy;
  /// false (state untouched) when the gate rejects it. Innovation and NIS recorded either way.
  bool correct(const Vector3<Scalar>& y, bool aided) noexcept {
    const Scalar g = cfg_.gravity;
    const Scalar res = aided ? cfg_.aided_residual_std : cfg_.unaided_residual_std;
    const Scalar r = cfg_.accel_noise_std * cfg_.accel_noise_std + res * res;
    innovation_ = y - g * x_.template head<3>();
    State x = x_;
    Covariance P = P_;
    Scalar nis = Scalar(0);
    for (int i = 0; i < 3; ++i) {  // H_i = g e_i: S_i = g^2 P_ii + r, K_i = g P_:i / S_i
      const Scalar s = g * g * P(i, i) + r;
      const Scalar nu = y(i) - g * x(i);
      const State pc = P.col(i);
      const Scalar k = g / s;
      x += (k * nu) * pc;
      P.noalias() -= (k * g) * (pc * pc.transpose());
      nis += nu * nu / s;
      if (i == 0) est_.gain << pc(0) * k, -pc(4) * k;  // x-axis gains (u_x ~ theta, paper bias)
    }
    nis_ = nis;
    est_.innovation = innovation_.x() / g;  // ~ theta_a - theta near level [rad]
    est_.innovation_variance = P_(0, 0) + r / (g * g);
    if (!is_finite(nis_)) return false;
    const Scalar gate = aided ? cfg_.innovation_gate : cfg_.unaided_innovation_gate;
    if (gate > Scalar(0) && nis_ > gate && !reacquire_) return false;
    reacquire_ = false;
    // u's correction across u only: its part along u would rescale the length and so the
    // tangent step after normalize() (by 1 / (1 + nu_r / g): unbounded as |f| -> 0)
    const Vector3<Scalar> u = x_.template head<3>();
    const Vector3<Scalar> du = x.template head<3>() - u;
    x.template head<3>() = u + (du - u * u.dot(du));
    x_ = x;
    P_ = P;
    return true;
  }

  void initialize(const ImuSample<Scalar>& imu, const OdometrySample<Scalar>& odo) noexcept {
    initialized_ = true;
    const Vector3<Scalar>& f = imu.specific_force;
    const bool usable = accelerometer_usable(f, cfg_.min_specific_force);
    if (usable && cfg_.init_from_accel) {  // the robot is taken to be at rest
      x_.template head<3>() = f.normalized();
      const Scalar res = odo.valid ? cfg_.aided_residual_std : cfg_.unaided_residual_std;
      const Scalar r = cfg_.accel_noise_std * cfg_.accel_noise_std + res * res;
      P_.template topLeftCorner<3, 3>() =
          Matrix3<Scalar>::Identity() * (r / (cfg_.gravity * cfg_.gravity));
      constrain_covariance();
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
    if (!(usable && cfg_.init_from_accel)) {
      est_.roll = cfg_.initial_roll;
      est_.pitch = cfg_.initial_pitch;
    }
  }

  /// Back to unit length (one Newton step of 1/sqrt: |u| stays within 1e-12 of 1 at the steps'
  /// size of change; a far-off length is renormalised exactly), then constrain_covariance().
  void normalize() noexcept {
    using std::sqrt;
    const Scalar n2 = x_.template head<3>().squaredNorm();
    const Scalar d = n2 - Scalar(1);
    if (d > Scalar(-0.01) && d < Scalar(0.01))
      x_.template head<3>() *= (Scalar(3) - n2) / Scalar(2);
    else if (n2 > Scalar(0) && is_finite(n2))
      x_.template head<3>() /= sqrt(n2);
    constrain_covariance();
  }

  /// u's length is no attitude: the covariance keeps only u's tangent part (projected with
  /// T = I - u u^T) plus a small fixed variance 1e-4 along u, uncorrelated with the rest. The
  /// measurement's part along u (|f| - g, and g (cos(error) - 1)) still counts in the NIS, so
  /// the slip gate sees it (0.1 let a skid's start through on low_friction_ramp: 7.5 deg).
  void constrain_covariance() noexcept {
    const Vector3<Scalar> u = x_.template head<3>();
    const Matrix3<Scalar> T = Matrix3<Scalar>::Identity() - u * u.transpose();
    const Matrix3<Scalar> Puu = T * P_.template topLeftCorner<3, 3>() * T;
    const Matrix3<Scalar> Pub = T * P_.template topRightCorner<3, 3>();
    P_.template topLeftCorner<3, 3>() = Puu + Scalar(1e-4) * (u * u.transpose());
    P_.template topRightCorner<3, 3>() = Pub;
    P_.template bottomLeftCorner<3, 3>() = Pub.transpose();
  }

  /// The vertical's variance across itself: half the trace of the tangent part [rad^2].
  Scalar tangent_variance() const noexcept {
    const Vector3<Scalar> u = x_.template head<3>();
    const Matrix3<Scalar>& Puu = P_.template topLeftCorner<3, 3>();
    return (Puu.trace() - u.dot(Puu * u)) / Scalar(2);
  }

  /// Adds (target - tangent_variance()) (I - u u^T) to the vertical's covariance if positive.
  void raise_tangent_variance(const Scalar& target) noexcept {
    const Scalar add = target - tangent_variance();
    if (!(add > Scalar(0))) return;
    const Vector3<Scalar> u = x_.template head<3>();
    P_.template topLeftCorner<3, 3>() += add * (Matrix3<Scalar>::Identity() - u * u.transpose());
  }

  /// d(roll, theta)/du at the current u (unit).
  Eigen::Matrix<Scalar, 2, 3> output_jacobian() const noexcept {
    using std::max;
    using std::sqrt;
    const Vector3<Scalar> u = x_.template head<3>();
    const Scalar rho2 = max(u.y() * u.y() + u.z() * u.z(), Scalar(1e-12));
    const Scalar rho = sqrt(rho2);
    Eigen::Matrix<Scalar, 2, 3> J;
    J << Scalar(0), u.z() / rho2, -u.y() / rho2, rho, -u.x() * u.y() / rho, -u.x() * u.z() / rho;
    return J;
  }

  bool finite_state() const noexcept {
    return x_.allFinite() && P_.allFinite() && est_.gain.allFinite() &&
           is_finite(est_.innovation) && is_finite(est_.innovation_variance);
  }

  void publish() noexcept {
    using std::atan2;
    using std::sqrt;
    const Vector3<Scalar> u = x_.template head<3>();
    const Scalar rho = sqrt(u.y() * u.y() + u.z() * u.z());
    est_.roll = atan2(u.y(), u.z());
    est_.pitch = atan2(u.x(), rho);
    est_.bias = -x_(4);  // paper-sign pitch-rate bias = -FLU y bias
    // (theta, -b_y): d theta/du = (rho, -u_x u_y / rho, -u_x u_z / rho)
    const Scalar inv = rho > Scalar(1e-9) ? Scalar(1) / rho : Scalar(0);
    const Vector3<Scalar> jt(rho, -u.x() * u.y() * inv, -u.x() * u.z() * inv);
    const Scalar pt = jt.dot(P_.template topLeftCorner<3, 3>() * jt);
    const Scalar ptb = -jt.dot(P_.template block<3, 1>(0, 4));
    est_.covariance << pt, ptb, ptb, P_(4, 4);
  }

  InclinationFilterConfig<Scalar> cfg_;
  Vector3<Scalar> lever_ = Vector3<Scalar>::Zero();
  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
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
