// Pitch-filter calibration files (written by lpv_calibrate, read by lpv_sim): the Kalman
// filter's q and R of eq. (25) and its initial gyro bias, with optional standard errors, fit
// figures and provenance. The loader is strict: unknown, missing, mistyped or non-finite
// values are a ConfigError "FILE: KEY: reason". Example: config/calibration/example.yaml.
//
//   kalman:            {q: Q, r: R [rad^2], initial_bias: B [rad/s, paper sign]}   (required)
//   standard_errors:   {q, r, initial_bias, log_q, log_r}                          (optional)
//   fit:               {log_likelihood, nis_mean, nis_bounds_95: [lo, hi], nis_consistent,
//                       samples, innovations, sample_period [s], duration [s], iterations,
//                       converged, identified, hessian}                            (optional)
//   source:            {recording, tool}                                           (optional)
#pragma once

#include <cstdint>
#include <optional>
#include <string>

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

struct CalibrationFile {
  std::string file;           ///< where it was read from (empty when built in memory)
  double q = 0.01;            ///< eq. (25) process-noise scale
  double r = 4e-4;            ///< eq. (25) R = Var(eta_a) [rad^2]
  double initial_bias = 0.0;  ///< initial gyro bias (paper sign) [rad/s]
  std::optional<CalibrationStandardErrors> standard_errors;
  std::optional<CalibrationFit> fit;
  std::string recording;  ///< source.recording (may be empty)
  std::string tool;       ///< source.tool (may be empty)

  /// `base` with q, r and initial_bias replaced.
  KalmanPitchConfig<double> apply_to(KalmanPitchConfig<double> base) const {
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
