// Run metrics of a closed-loop trace (the keys of metrics.json, docs/outputs.md).
#pragma once

#include <optional>
#include <vector>

#include "lpv_tracker/sim/closed_loop.hpp"

namespace lpv_tracker {
namespace sim {

struct MetricsOptions {
  double control_dt = 0.01;             ///< row spacing [s]
  double slope_threshold = 0.0349066;   ///< |theta_true| above this counts as a slope [rad] (2 deg)
  double recovery_position_tol = 0.02;  ///< |e1|, |e2| below this counts as recovered [m]
  double recovery_heading_tol = 0.02;   ///< |e3| below this counts as recovered [rad]
  double recovery_hold = 2.0;           ///< ... when they stay there this long [s]
  /// Pitch re-convergence after an IMU fault: from this time [s] (lpv_sim: the end of the
  /// scenario's first IMU fault) until |theta_kf - theta_true| < reconvergence_pitch_tol holds
  /// for reconvergence_hold. Empty: not computed.
  std::optional<double> pitch_event_time;
  double reconvergence_pitch_tol = 0.0174533;  ///< [rad] (1 deg)
  double reconvergence_hold = 1.0;             ///< [s]
};

struct Metrics {
  double duration_s = 0;
  double rms_e1 = 0, rms_e2 = 0, rms_e3 = 0;  ///< [m, m, rad]
  double max_abs_e2 = 0;                      ///< [m]
  /// RMS of (ground_speed - v_r0) on slopes [m/s]; empty when the run never leaves the flat.
  std::optional<double> ground_speed_rms_error;
  double pitch_rmse = 0, pitch_rmse_kf = 0, pitch_rmse_accel = 0, pitch_rmse_gyro = 0;  ///< [rad]
  double time_outside_polytope = 0;                                                     ///< [s]
  /// From the end of the first disturbance until the errors are within the tolerances and stay
  /// there for recovery_hold [s]; empty without a disturbance or when they never settle.
  std::optional<double> recovery_time;
  double max_abs_pitch_error_kf = 0;  ///< max |theta_kf - theta_true| [rad]
  /// The inclination filter: RMS and max of (theta_incl - theta_true), RMS of (roll_incl -
  /// roll_true) [rad], and the time it flagged wheel slip [s].
  double pitch_rmse_incl = 0, max_abs_pitch_error_incl = 0, roll_rmse_incl = 0;
  double incl_slip_time = 0;
  /// Time from pitch_event_time until the Kalman pitch has re-converged [s]; empty without an
  /// event time or when it never re-converges.
  std::optional<double> pitch_reconvergence_time;
};

/// Metrics over the rows (at least one). Rows after the reference finished are included.
Metrics compute_metrics(const std::vector<TraceRow>& rows, const MetricsOptions& options);

}  // namespace sim
}  // namespace lpv_tracker
