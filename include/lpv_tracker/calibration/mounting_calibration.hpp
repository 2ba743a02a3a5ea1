// IMU mounting calibration (docs/design.md section 12.2; library lpv_tracker_calibration, Ceres):
// the mounting offsets (roll, pitch, yaw; imu_mounting.hpp) of an IMU relative to the body and
// its 3-axis gyro bias, from quasi-static windows of a recording: rests, or straight runs at
// constant speed on a plane, where the specific force is gravity alone and the body does not
// turn. In window i (mean over its samples, sensor axes)
//   f_i = g R_bs^T u(phi_i, theta_i) + noise,   u(phi, theta) = (sin theta, sin phi cos theta,
//                                                                cos phi cos theta)
//   w_i = b_g(t_i) + noise
// (u: the direction of gravity's reaction in the body for a body tilt of roll phi, pitch theta;
// g [m/s^2] is fitted too, so an accelerometer scale error is not an inconsistency). The ground
// of each window says what is known of its tilt (RestGround): level, a known tilt, the fall line
// of a plane (roll 0, pitch unknown), or nothing; and a window can be another one turned by
// 180 deg on the same plane (tilt negated) or at the same place (same tilt).
//
// What makes which offset observable (checked on the Jacobian; refused otherwise):
//  - roll and pitch offsets: one window of known tilt (level or known), or a plane driven both
//    ways (a window and its reverse: the mean of their readings is the plane's normal);
//  - yaw offset: a known non-level tilt, or the fall line driven both ways (the difference of
//    the readings is body x); on level ground, or with unknown tilts, a yaw offset turns the
//    readings about gravity and cannot be seen at rest;
//  - gyro bias: any window (the body does not turn).
// The accelerometer means are fitted by Ceres (Levenberg-Marquardt, AutoDiff), the standard
// errors come from ceres::Covariance; the gyro bias is the generalised least-squares mean
// (closed form), with a random-walk term when the bias drifts. The noise of each window's mean
// is estimated from the data by batch means (blocks of block_seconds). Consistency: the
// residual chi-square of each part against its distribution (dof = residuals - parameters).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/calibration/pitch_calibration.hpp"

namespace lpv_tracker {
namespace calibration {

/// What is known of the body's tilt in a window.
enum class RestGround {
  level,      ///< tilt (0, 0)
  known,      ///< tilt (roll, pitch) given
  fall_line,  ///< straight along a plane's fall line: roll 0, pitch unknown
  free,       ///< roll and pitch unknown
  reverse,    ///< window `other` turned by 180 deg on the same plane: tilt = -(its tilt)
  same,       ///< at the tilt of window `other`
};

const char* to_string(RestGround g) noexcept;

struct RestWindow {
  double start = 0.0;  ///< [s], recording time
  double end = 0.0;    ///< [s]
  RestGround ground = RestGround::free;
  double roll = 0.0;   ///< known tilt [rad] (ground known)
  double pitch = 0.0;  ///< known tilt [rad], positive nose up (ground known)
  int other = -1;      ///< 0-based window index (ground reverse, same); an earlier window
};

struct MountingOptions {
  double block_seconds = 0.5;  ///< batch-means block length [s]
  double min_window_seconds = 2.0;  ///< shorter windows are refused [s]
  /// Gyro bias random walk [rad/s/sqrt(s)] (0: constant bias); widens the gyro residuals.
  double gyro_bias_random_walk = 0.0;
  double confidence = 0.99;  ///< of the chi-square consistency checks (upper quantile)
  /// A standard error of an offset above this [rad] leaves it not identified.
  double max_offset_standard_error = 0.0087;  // 0.5 deg
  int max_iterations = 200;

  void validate() const;
};

/// One window's data and fit.
struct WindowFit {
  double start = 0.0, end = 0.0;  ///< [s]
  std::size_t samples = 0;
  std::size_t blocks = 0;
  Eigen::Vector3d mean_force = Eigen::Vector3d::Zero();  ///< sensor axes [m/s^2]
  Eigen::Vector3d mean_rate = Eigen::Vector3d::Zero();   ///< sensor axes [rad/s]
  double roll = 0.0, pitch = 0.0;  ///< body tilt, known or fitted [rad]
  double chi_square = 0.0;         ///< its accelerometer residuals' share
};

struct MountingResult {
  Eigen::Vector3d offsets = Eigen::Vector3d::Zero();  ///< roll, pitch, yaw [rad]
  Eigen::Vector3d se_offsets = Eigen::Vector3d::Zero();
  Eigen::Matrix3d offsets_covariance = Eigen::Matrix3d::Zero();  ///< ceres::Covariance [rad^2]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< sensor axes, mid-recording [rad/s]
  Eigen::Vector3d se_gyro_bias = Eigen::Vector3d::Zero();
  double gravity = 0.0, se_gravity = 0.0;  ///< fitted |g| [m/s^2]
  std::vector<WindowFit> windows;
  /// Noise of the block means, pooled over the windows (per axis) [m/s^2], [rad/s].
  Eigen::Vector3d accel_block_std = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_block_std = Eigen::Vector3d::Zero();
  /// Residual chi-squares, degrees of freedom and their upper `confidence` quantiles.
  double accel_chi_square = 0.0, gyro_chi_square = 0.0;
  int accel_dof = 0, gyro_dof = 0;
  double accel_chi_square_bound = 0.0, gyro_chi_square_bound = 0.0;
  bool consistent = false;  ///< both within their bounds (a dof of 0 tests nothing: false)
  /// Which offsets the windows determine (roll, pitch, yaw).
  bool observable[3] = {false, false, false};
  bool converged = false;
  bool identified = false;  ///< converged, all three offsets observable, small standard errors
  int iterations = 0;
  std::vector<std::string> problems;  ///< why not identified
  std::vector<std::string> warnings;  ///< e.g. inconsistent residuals
  double wall_time_s = 0.0;
};

/// Fits the mounting and gyro bias. Throws std::invalid_argument for bad windows (outside the
/// recording, too short, overlapping, a bad `other`), naming the window.
MountingResult calibrate_mounting(const ImuRecording& recording,
                                  const std::vector<RestWindow>& windows,
                                  const MountingOptions& options = {});

/// Parses "T0:T1:GROUND" (times [s]; GROUND level | known:PITCH_DEG:ROLL_DEG | fall-line | free |
/// reverse:K | same:K, K the 1-based number of an earlier window). std::invalid_argument naming
/// the text.
RestWindow parse_rest_window(const std::string& text);

}  // namespace calibration
}  // namespace lpv_tracker
