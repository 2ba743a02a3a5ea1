// Calibration files (written by lpv_calibrate, read by lpv_sim): the pitch Kalman filter's q and
// R of eq. (25) and its initial gyro bias, with optional standard errors, fit figures and
// provenance; and/or the IMU's mounting offsets and 3-axis gyro bias (lpv_calibrate --fit
// mounting). The loader is strict: unknown, missing, mistyped or non-finite values are a
// ConfigError "FILE: KEY: reason". Examples: config/calibration/example.yaml, mounting.yaml.
//
//   kalman:            {q: Q, r: R [rad^2], initial_bias: B [rad/s, paper sign]}
//   mounting:          {offsets: [roll, pitch, yaw] [rad], gyro_bias: [x, y, z] [rad/s, sensor
//                       axes], standard_errors: {offsets, gyro_bias} (optional),
//                       fit: {...} (optional, MountingFit)}
//                      (kalman, mounting or both)
//   standard_errors:   {q, r, initial_bias, log_q, log_r}                          (optional)
//   fit:               {log_likelihood, nis_mean, nis_bounds_95: [lo, hi], nis_consistent,
//                       samples, innovations, sample_period [s], duration [s], iterations,
//                       converged, identified, hessian}                            (optional)
//   source:            {recording, tool}                                           (optional)
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "lpv_tracker/imu_mounting.hpp"
#include "lpv_tracker/io/config_error.hpp"
#include "lpv_tracker/kalman_pitch_filter.hpp"

namespace lpv_tracker {
namespace io {

struct CalibrationStandardErrors {
  double q = 0.0;             ///< of q (delta method from log q)
  double r = 0.0;             ///< of R [rad^2]
  double initial_bias = 0.0;  ///< of b_0 [rad/s]
  double log_q = 0.0;         ///< of log q (from the inverse Hessian)
  double log_r = 0.0;         ///< of log R
};

struct CalibrationFit {
  double log_likelihood = 0.0;  ///< final innovation log-likelihood [nats]
  double nis_mean = 0.0;        ///< mean normalised innovation squared (1 when consistent)
  double nis_lower = 0.0;       ///< its chi-square 95% bounds
  double nis_upper = 0.0;
  bool nis_consistent = false;
  std::uint64_t samples = 0;      ///< IMU samples in the recording
  std::uint64_t innovations = 0;  ///< terms of the likelihood
  double sample_period = 0.0;     ///< [s]
  double duration = 0.0;          ///< [s]
  std::uint64_t iterations = 0;   ///< optimiser iterations
  bool converged = false;
  bool identified = false;  ///< q and R were separable (finite, small standard errors)
  std::string hessian;      ///< how the standard errors were computed
};

/// The figures of a mounting fit (MountingResult of lpv_calibrate --fit mounting).
struct MountingFit {
  double gravity = 0.0;  ///< fitted |g| [m/s^2]
  double accel_chi_square = 0.0, accel_chi_square_bound = 0.0;
  double gyro_chi_square = 0.0, gyro_chi_square_bound = 0.0;
  std::uint64_t accel_dof = 0, gyro_dof = 0;
  double confidence = 0.0;  ///< of the bounds
  bool consistent = false;
  bool identified = false;
  std::uint64_t windows = 0;  ///< rest windows used
};

/// The IMU's mounting on the body and its gyro bias (imu_mounting.hpp).
struct MountingCalibration {
  Eigen::Vector3d offsets = Eigen::Vector3d::Zero();    ///< roll, pitch, yaw [rad]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< sensor axes [rad/s]
  std::optional<Eigen::Vector3d> se_offsets;            ///< one sigma [rad]
  std::optional<Eigen::Vector3d> se_gyro_bias;          ///< one sigma [rad/s]
  std::optional<MountingFit> fit;

  /// What the estimators apply to every sample (sim::EstimatorSpec::imu_correction).
  ImuCorrection<double> correction() const {
    return ImuCorrection<double>::from_offsets(offsets, gyro_bias);
  }
};

struct CalibrationFile {
  std::string file;           ///< where it was read from (empty when built in memory)
  bool has_kalman = true;     ///< the kalman block is there (else q, r, initial_bias unused)
  double q = 0.01;            ///< eq. (25) process-noise scale
  double r = 4e-4;            ///< eq. (25) R = Var(eta_a) [rad^2]
  double initial_bias = 0.0;  ///< initial gyro bias (paper sign) [rad/s]
  std::optional<CalibrationStandardErrors> standard_errors;
  std::optional<CalibrationFit> fit;
  std::optional<MountingCalibration> mounting;
  std::string recording;  ///< source.recording (may be empty)
  std::string tool;       ///< source.tool (may be empty)

  /// `base` with q, r and initial_bias replaced (unchanged without a kalman block).
  KalmanPitchConfig<double> apply_to(KalmanPitchConfig<double> base) const {
    if (!has_kalman) return base;
    base.q = q;
    base.r = r;
    base.initial_bias = initial_bias;
    return base;
  }
};

/// Reads and checks a calibration file. Throws ConfigError.
CalibrationFile load_calibration_file(const std::string& path);

/// The YAML text of a calibration file (what load_calibration_file reads back), with comments
/// giving the units.
std::string format_calibration_yaml(const CalibrationFile& c);

}  // namespace io
}  // namespace lpv_tracker
