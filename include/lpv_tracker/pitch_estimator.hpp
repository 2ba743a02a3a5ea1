// Pitch estimation behind one interface (paper section 4): accelerometer-only (eq. 21 in our
// frames), gyro-only integration (eq. 22) and, in kalman_pitch_filter.hpp, the Kalman fusion of
// eqs. (23)-(25). theta is positive when climbing; a FLU IMU reports a_x = +g sin(theta) and a
// nose-up rate as angular_rate.y() < 0, so the paper's pitch rate is omega = -angular_rate.y().
//
// Common update(imu, dt) rules:
//  - the first sample (or the first after reset()) initialises the estimator, status initialized;
//  - finite dt < 0 (time jumped backwards): reset() and initialise from this sample, status reset
//    (the Kalman filter also does so for dt > KalmanPitchConfig::max_dt, a jump forwards);
//  - dt == 0 or non-finite: the estimate is kept, status invalid_dt;
//  - non-finite gyro rate, or one beyond the config's max_rate (100 rad/s by default, beyond
//    every MEMS gyro's full scale: a corrupted sample), in the estimators that use it: estimate
//    kept, status invalid_input;
//  - a step that overflows (absurdly large dt or rate): the gyro-only estimator keeps its
//    estimate (invalid_input), the Kalman filter resets and re-initialises (reset);
//  - unusable accelerometer sample (non-finite, |a| < min_specific_force, or outside the
//    innovation gate): no measurement update, status measurement_rejected.
// update_with_odometry(imu, odometry, dt) also hands over the wheel odometry of the sample's
// time; estimators that do not use it (accelerometer, gyro, the paper's Kalman filter) ignore it
// and step exactly as update(imu, dt). The inclination filter (inclination_filter.hpp) removes
// the robot's own acceleration with it.
#pragma once

#include <cmath>
#include <stdexcept>

#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

enum class EstimatorStatus {
  ok,                    ///< normal step
  initialized,           ///< first sample: the estimator was initialised from it
  reset,                 ///< time jump (dt < 0, ...): reset and re-initialised from this sample
  invalid_dt,            ///< dt non-finite or zero: previous estimate kept
  invalid_input,         ///< non-finite or absurd (> max_rate) gyro rate: estimate kept
  measurement_rejected,  ///< accelerometer sample not used (prediction only, if any)
};

inline const char* to_string(EstimatorStatus s) noexcept {
  switch (s) {
    case EstimatorStatus::ok:
      return "ok";
    case EstimatorStatus::initialized:
      return "initialized";
    case EstimatorStatus::reset:
      return "reset";
    case EstimatorStatus::invalid_dt:
      return "invalid_dt";
    case EstimatorStatus::invalid_input:
      return "invalid_input";
    case EstimatorStatus::measurement_rejected:
      return "measurement_rejected";
  }
  return "unknown";
}

/// Output of one estimator step.
template <typename Scalar = double>
struct PitchEstimate {
  Scalar pitch = Scalar(0);  ///< theta [rad], positive when climbing
  Scalar bias = Scalar(0);   ///< gyro bias of the paper-sign pitch rate [rad/s] (= -FLU y bias)
  Matrix2<Scalar> covariance = Matrix2<Scalar>::Zero();  ///< of (pitch, bias) [rad^2, ...]
  Scalar innovation = Scalar(0);           ///< theta_a - predicted pitch [rad] (Kalman only)
  Scalar innovation_variance = Scalar(0);  ///< S = H P- H^T + R [rad^2] (Kalman only)
  Vector2<Scalar> gain = Vector2<Scalar>::Zero();  ///< Kalman gain (Kalman only)
  bool measurement_used = false;  ///< an accelerometer measurement was fused in this step
  EstimatorStatus status = EstimatorStatus::initialized;
  Scalar roll = Scalar(0);  ///< phi [rad], + = left side up (inclination filter only, else 0)
  /// Wheel slip: odometry and IMU disagreed beyond the gate in this step, so the odometry-aided
  /// measurement was not fused (inclination filter only).
  bool slip = false;
};

/// The wheel odometry at an IMU sample's time: what the robot's encoders give.
template <typename Scalar = double>
struct OdometrySample {
  Scalar left_rate = Scalar(0);   ///< left wheel rate relative to the chassis, + = forward [rad/s]
  Scalar right_rate = Scalar(0);  ///< right wheel rate [rad/s]
  Scalar speed = Scalar(0);       ///< r (left_rate + right_rate) / 2 [m/s]
  bool valid = false;             ///< false: no odometry (the estimators run without it)
};

/// An OdometrySample from the wheel rates [rad/s] and the wheel radius [m]; not valid if any
/// input is non-finite.
template <typename Scalar = double>
inline OdometrySample<Scalar> odometry_from_wheel_rates(const Scalar& left_rate,
                                                        const Scalar& right_rate,
                                                        const Scalar& wheel_radius) noexcept {
  OdometrySample<Scalar> o;
  o.left_rate = left_rate;
  o.right_rate = right_rate;
  o.speed = wheel_radius * (left_rate + right_rate) / Scalar(2);
  o.valid = is_finite(o.speed);
  return o;
}

/// eq. (21) in FLU: theta_a = atan2(a_x, sqrt(a_y^2 + a_z^2)) [rad] from specific force [m/s^2].
template <typename Scalar = double>
inline Scalar accelerometer_pitch(const Vector3<Scalar>& specific_force) noexcept {
  using std::atan2;
  using std::sqrt;
  const Scalar ay = specific_force.y();
  const Scalar az = specific_force.z();
  return atan2(specific_force.x(), sqrt(ay * ay + az * az));
}

/// The paper's pitch rate (positive nose-up) from a FLU gyro sample [rad/s].
template <typename Scalar = double>
inline Scalar paper_pitch_rate(const ImuSample<Scalar>& imu) noexcept {
  return -imu.angular_rate.y();
}

/// True when the accelerometer sample is finite and |a| >= min_norm [m/s^2].
template <typename Scalar = double>
inline bool accelerometer_usable(const Vector3<Scalar>& a, const Scalar& min_norm) noexcept {
  if (!is_finite(a.x()) || !is_finite(a.y()) || !is_finite(a.z())) return false;
  return a.squaredNorm() >= min_norm * min_norm;
}

/// The common interface. Implementations are noexcept and allocation-free in update().
template <typename Scalar = double>
class PitchEstimator {
 public:
  virtual ~PitchEstimator() = default;
  /// One step with the sample and the time since the previous sample dt [s] (rules above).
  virtual PitchEstimate<Scalar> update(const ImuSample<Scalar>& imu, const Scalar& dt) noexcept = 0;
  /// The same step with the wheel odometry of the sample's time; by default it is ignored.
  virtual PitchEstimate<Scalar> update_with_odometry(const ImuSample<Scalar>& imu,
                                                     const OdometrySample<Scalar>& /*odometry*/,
                                                     const Scalar& dt) noexcept {
    return update(imu, dt);
  }
  /// Back to the configured initial state; the next sample initialises again.
  virtual void reset() noexcept = 0;
  /// The latest estimate.
  virtual const PitchEstimate<Scalar>& estimate() const noexcept = 0;
  virtual const char* name() const noexcept = 0;

  /// Convenience for time-stamped samples: dt = stamp - previous stamp [s] (the first call
  /// passes dt = 0, which initialises). A backwards stamp resets (dt < 0 rule).
  PitchEstimate<Scalar> update_at(const ImuSample<Scalar>& imu, const Scalar& stamp) noexcept {
    Scalar dt = Scalar(0);
    if (has_stamp_) dt = stamp - last_stamp_;
    if (is_finite(stamp)) {
      last_stamp_ = stamp;
      has_stamp_ = true;
    }
    return update(imu, dt);
  }

 protected:
  PitchEstimator() = default;
  PitchEstimator(const PitchEstimator&) = default;
  PitchEstimator& operator=(const PitchEstimator&) = default;

 private:
  Scalar last_stamp_ = Scalar(0);
  bool has_stamp_ = false;
};

template <typename Scalar = double>
struct AccelerometerPitchConfig {
  Scalar r = Scalar(4e-4);  ///< reported variance of theta_a [rad^2] (covariance(0, 0))
  Scalar min_specific_force = Scalar(1);  ///< |a| below this is rejected [m/s^2]

  void validate() const {
    if (!is_finite(r) || !(r > Scalar(0)))
      throw std::invalid_argument("AccelerometerPitchConfig.r: must be finite and > 0 [rad^2]");
    if (!is_finite(min_specific_force) || min_specific_force < Scalar(0))
      throw std::invalid_argument(
          "AccelerometerPitchConfig.min_specific_force: must be finite and >= 0 [m/s^2]");
  }
};

/// Accelerometer-only pitch, eq. (21). Ignores the gyro; bias is 0.
template <typename Scalar = double>
class AccelerometerPitch final : public PitchEstimator<Scalar> {
 public:
  explicit AccelerometerPitch(const AccelerometerPitchConfig<Scalar>& cfg = {}) : cfg_(cfg) {
    cfg_.validate();
    reset();
  }

  PitchEstimate<Scalar> update(const ImuSample<Scalar>& imu, const Scalar& dt) noexcept override {
    EstimatorStatus st = EstimatorStatus::ok;
    if (!initialized_) {
      st = EstimatorStatus::initialized;
    } else if (is_finite(dt) && dt < Scalar(0)) {
      reset();
      st = EstimatorStatus::reset;
    } else if (!is_finite(dt) || dt == Scalar(0)) {
      est_.status = EstimatorStatus::invalid_dt;
      est_.measurement_used = false;
      return est_;
    }
    initialized_ = true;
    if (accelerometer_usable(imu.specific_force, cfg_.min_specific_force)) {
      est_.pitch = accelerometer_pitch(imu.specific_force);
      est_.measurement_used = true;
      est_.status = st;
    } else {  // a reset or initialisation is still reported as such
      est_.measurement_used = false;
      est_.status = st == EstimatorStatus::ok ? EstimatorStatus::measurement_rejected : st;
    }
    return est_;
  }

  void reset() noexcept override {
    est_ = PitchEstimate<Scalar>{};
    est_.covariance(0, 0) = cfg_.r;
    initialized_ = false;
  }
  const PitchEstimate<Scalar>& estimate() const noexcept override { return est_; }
  const char* name() const noexcept override { return "accelerometer"; }
  const AccelerometerPitchConfig<Scalar>& config() const noexcept { return cfg_; }

 private:
  AccelerometerPitchConfig<Scalar> cfg_;
  PitchEstimate<Scalar> est_;
  bool initialized_ = false;
};

template <typename Scalar = double>
struct GyroPitchConfig {
  Scalar initial_pitch = Scalar(0);       ///< theta at the first sample [rad]
  Scalar bias = Scalar(0);                ///< known paper-sign rate bias subtracted [rad/s]
  Scalar rate_variance = Scalar(1e-6);    ///< gyro rate noise variance [(rad/s)^2]; P00 += var dt^2
  bool init_pitch_from_accel = false;     ///< take theta_a of the first sample as initial pitch
  Scalar min_specific_force = Scalar(1);  ///< for init_pitch_from_accel [m/s^2]
  Scalar max_rate = Scalar(100);  ///< a rate beyond this is no measurement [rad/s] (as Kalman's)

  void validate() const {
    if (!(max_rate > Scalar(0)))
      throw std::invalid_argument("GyroPitchConfig.max_rate: must be > 0 [rad/s] (+inf disables)");
    if (!is_finite(initial_pitch))
      throw std::invalid_argument("GyroPitchConfig.initial_pitch: must be finite [rad]");
    if (!is_finite(bias))
      throw std::invalid_argument("GyroPitchConfig.bias: must be finite [rad/s]");
    if (!is_finite(rate_variance) || rate_variance < Scalar(0))
      throw std::invalid_argument("GyroPitchConfig.rate_variance: must be finite and >= 0");
    if (!is_finite(min_specific_force) || min_specific_force < Scalar(0))
      throw std::invalid_argument("GyroPitchConfig.min_specific_force: must be finite and >= 0");
  }
};

/// Gyro-only integration, eq. (22): theta_k = theta_{k-1} + dt (omega - bias) with the paper's
/// rate omega = -angular_rate.y() (rectangle rule, the same prediction as eq. (23)).
template <typename Scalar = double>
class GyroPitch final : public PitchEstimator<Scalar> {
 public:
  explicit GyroPitch(const GyroPitchConfig<Scalar>& cfg = {}) : cfg_(cfg) {
    cfg_.validate();
    reset();
  }

  PitchEstimate<Scalar> update(const ImuSample<Scalar>& imu, const Scalar& dt) noexcept override {
    if (!initialized_ || (is_finite(dt) && dt < Scalar(0))) {
      const EstimatorStatus st =
          initialized_ ? EstimatorStatus::reset : EstimatorStatus::initialized;
      reset();
      if (cfg_.init_pitch_from_accel &&
          accelerometer_usable(imu.specific_force, cfg_.min_specific_force))
        est_.pitch = accelerometer_pitch(imu.specific_force);
      initialized_ = true;
      est_.status = st;
      return est_;
    }
    if (!is_finite(dt) || dt == Scalar(0)) {
      est_.status = EstimatorStatus::invalid_dt;
      return est_;
    }
    const Scalar w = paper_pitch_rate(imu);
    using std::abs;
    if (!(abs(w) <= cfg_.max_rate)) {  // non-finite, or beyond any gyro's range
      est_.status = EstimatorStatus::invalid_input;
      return est_;
    }
    const Scalar pitch = est_.pitch + dt * (w - cfg_.bias);  // eq. (22)
    const Scalar var = est_.covariance(0, 0) + cfg_.rate_variance * dt * dt;
    if (!is_finite(pitch) || !is_finite(var)) {  // a huge dt or rate overflowed
      est_.status = EstimatorStatus::invalid_input;
      return est_;
    }
    est_.pitch = pitch;
    est_.covariance(0, 0) = var;
    est_.status = EstimatorStatus::ok;
    return est_;
  }

  void reset() noexcept override {
    est_ = PitchEstimate<Scalar>{};
    est_.pitch = cfg_.initial_pitch;
    est_.bias = cfg_.bias;
    initialized_ = false;
  }
  const PitchEstimate<Scalar>& estimate() const noexcept override { return est_; }
  const char* name() const noexcept override { return "gyro"; }
  const GyroPitchConfig<Scalar>& config() const noexcept { return cfg_; }

 private:
  GyroPitchConfig<Scalar> cfg_;
  PitchEstimate<Scalar> est_;
  bool initialized_ = false;
};

}  // namespace lpv_tracker
