// Calibration of the pitch Kalman filter from an IMU recording (library lpv_tracker_calibration,
// src/calibration/, built when Ceres is found). This header is Eigen + std only.
//  - read_imu_csv: imu.csv as lpv_sim writes it (docs/outputs.md), the sample period from the
//    time stamps; errors name the file, line and sample.
//  - calibrate_pitch_filter: maximum-likelihood R, q (eq. 25) and initial gyro bias by the
//    prediction-error method (innovation_likelihood.hpp) with Ceres' L-BFGS on the exact
//    AutoDiff gradient of KalmanPitchFilter<ceres::Jet>; standard errors from the inverse of a
//    numeric Hessian (central differences of that exact gradient).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/calibration/consistency.hpp"
#include "lpv_tracker/kalman_pitch_filter.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace calibration {

/// A recording that cannot be used. what() reads "FILE: line L (sample S): reason" (or
/// "FILE: reason" when the whole file is at fault); line() and sample() are 0 then.
class RecordingError : public std::runtime_error {
 public:
  RecordingError(const std::string& file, std::size_t line, std::size_t sample,
                 const std::string& reason);
  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }      ///< 1-based line of the file
  std::size_t sample() const noexcept { return sample_; }  ///< 1-based data row
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string file_;
  std::size_t line_;
  std::size_t sample_;
  std::string reason_;
};

struct ImuRecording {
  std::string file;                        ///< source (for messages)
  std::vector<double> time;                ///< [s]
  std::vector<ImuSample<double>> samples;  ///< FLU specific force [m/s^2], rate [rad/s]
  double period = 0.0;                     ///< sample period Ts [s]
};

struct ImuCsvOptions {
  /// Largest allowed |dt_k - Ts| / Ts, Ts the median step (jitter of the time stamps).
  double max_period_deviation = 0.01;
  std::size_t min_samples = 200;  ///< fewer samples: "too short" error

  void validate() const {
    if (!std::isfinite(max_period_deviation) || max_period_deviation <= 0.0 ||
        max_period_deviation >= 1.0)
      throw std::invalid_argument("ImuCsvOptions.max_period_deviation: must be in (0, 1)");
    if (min_samples < 3) throw std::invalid_argument("ImuCsvOptions.min_samples: must be >= 3");
  }
};

/// Reads imu.csv (header "t,ax,ay,az,gx,gy,gz", one sample a row). Throws RecordingError for
/// an unreadable, empty or too short file, a malformed or non-finite value, a non-increasing
/// or irregular time stamp.
ImuRecording read_imu_csv(const std::string& path, const ImuCsvOptions& options = {});

/// Checks a recording built in memory (same rules as read_imu_csv; period from the stamps).
void check_recording(ImuRecording& recording, const ImuCsvOptions& options = {});

struct CalibrationOptions {
  double initial_r = 0.0;   ///< start of R [rad^2]; 0: from the accelerometer pitch
  double initial_q = 1e-4;  ///< start of q
  /// Prior variance of b_0 in the fit [(rad/s)^2]: tiny, so b_0 is a parameter, not a prior.
  double p0_bias = 1e-12;
  double min_specific_force = 1.0;  ///< [m/s^2] (the filter's)
  int max_iterations = 500;         ///< L-BFGS iterations
  /// A standard error of log q or log R above this (a factor e^x) means the recording cannot
  /// separate q from R: the result is flagged not identified.
  double max_log_standard_error = 1.0;
  /// A standard error of b_0 above this [rad/s] means the initial bias is not identified
  /// (typically a huge fitted q: the bias is free to wander from the first sample on).
  double max_bias_standard_error = 0.005;
  /// Lags of the innovation whiteness (Ljung-Box) test.
  int whiteness_lags = 20;

  void validate() const;
};

struct CalibrationResult {
  double r = 0.0;                                        ///< R [rad^2]
  double q = 0.0;                                        ///< q of eq. (25)
  double initial_bias = 0.0;                             ///< b_0 [rad/s], paper sign
  double se_r = 0.0, se_q = 0.0, se_initial_bias = 0.0;  ///< one-sigma standard errors
  double se_log_r = 0.0, se_log_q = 0.0;
  /// Covariance of (log R, log q, b_0) = inverse Hessian of the negative log-likelihood.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
  double log_likelihood = 0.0;  ///< at the optimum [nats]
  double gradient_norm = 0.0;   ///< max-norm of the gradient at the optimum
  double nis_mean = 0.0;        ///< mean NIS with the estimates
  ChiSquareBounds nis_bounds;   ///< its 95% bounds (chi-square, 1 dof per innovation)
  bool nis_consistent = false;
  /// Ljung-Box statistic of the normalised innovations over whiteness_lags lags, and its
  /// chi-square 95% quantile: above it the innovations are not white, i.e. the recording does
  /// not follow the filter's model (theta_a = theta + white noise), e.g. the robot accelerated.
  double ljung_box = 0.0;
  double ljung_box_bound = 0.0;
  bool innovations_white = false;
  std::size_t samples = 0;
  std::size_t innovations = 0;
  double period = 0.0;    ///< [s]
  double duration = 0.0;  ///< [s]
  int iterations = 0;
  bool converged = false;
  /// q and R separated and b_0 fixed: converged, Hessian positive definite, standard errors
  /// of log q, log R and b_0 below their limits. False: the numbers are not to be used.
  bool identified = false;
  std::vector<std::string> problems;  ///< why not identified (empty when identified)
  std::vector<std::string> warnings;  ///< advisory: non-white innovations, NIS out of bounds
  std::string solver_report;          ///< Ceres' one-line summary
  double wall_time_s = 0.0;           ///< time of the fit (optimisation + Hessian + diagnostics)

  /// The base filter configuration with these q, r, initial_bias.
  KalmanPitchConfig<double> apply_to(KalmanPitchConfig<double> base) const {
    base.q = q;
    base.r = r;
    base.initial_bias = initial_bias;
    return base;
  }
};

/// The fit. Throws std::invalid_argument for bad options or a recording shorter than 3 samples.
CalibrationResult calibrate_pitch_filter(const ImuRecording& recording,
                                         const CalibrationOptions& options = {});

/// The filter's per-sample output with a given configuration (for diagnostics and tests).
std::vector<PitchEstimate<double>> run_filter(const ImuRecording& recording,
                                              const KalmanPitchConfig<double>& config);

}  // namespace calibration
}  // namespace lpv_tracker
