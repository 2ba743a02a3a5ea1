// Run metrics of a closed-loop trace (the keys of metrics.json, docs/outputs.md).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "lpv_tracker/sim/closed_loop.hpp"
#include "lpv_tracker/sim/run_phases.hpp"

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
  /// The run's phases (run_phases()). Set: the whole-run metrics cover the reference's span
  /// only (rows before phases->reference_end), each phase gets its own metrics and the stop its
  /// settling metrics. Empty: every row counts and there are no phase or stop metrics.
  std::optional<PhaseSchedule> phases;
  double stop_settle_tol = 0.005;  ///< |(e1, e2)| below this counts as settled at the stop [m]
  double stop_settle_hold = 1.0;   ///< ... when it stays there this long [s]
};

/// The error metrics of the rows of one phase (docs/outputs.md "Phases").
struct PhaseMetrics {
  double duration_s = 0;                                     ///< [s]
  double rms_e1 = 0, rms_e2 = 0, rms_e3 = 0;                 ///< [m, m, rad]
  double max_abs_e1 = 0, max_abs_e2 = 0, max_abs_e3 = 0;     ///< [m, m, rad]
  std::optional<double> ground_speed_rms_error;              ///< rows with v_r0 > 0 [m/s]
  double pitch_rmse = 0, pitch_rmse_kf = 0, pitch_rmse_incl = 0;  ///< [rad]
  double pitch_rmse_accel = 0, pitch_rmse_gyro = 0;               ///< [rad]
  double max_abs_pitch_error_kf = 0;                              ///< [rad]
  double time_outside_polytope = 0;                          ///< [s]
};

struct Metrics {
  double duration_s = 0;     ///< every row [s]
  double metric_span_s = 0;  ///< the rows the whole-run error metrics cover [s]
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
  /// With MetricsOptions::phases: the metrics of each phase (index: RunPhase), empty for a
  /// phase without rows.
  std::array<std::optional<PhaseMetrics>, kRunPhaseCount> phases{};
  /// With MetricsOptions::phases: the stop. Overshoot: max |e1| from the start of the stop ramp
  /// (the reference end for a step stop) to the end of the stop phase [m]; settling time: from
  /// the reference end until |(e1, e2)| < stop_settle_tol holds for stop_settle_hold [s], empty
  /// when it never does within the run; final error: |(e1, e2)| at the last stop-phase row [m].
  std::optional<double> stop_overshoot, stop_settling_time, stop_final_error;
};

/// The metrics of a run computed as its rows stream: add() takes one row per control period
/// (in time order; noexcept, no allocation), finish() gives the metrics of the rows so far.
/// Its state has a fixed size (sums, maxima and the current run of each settling search), so
/// memory does not grow with the run's duration; the numbers are those of the whole series
/// (same sums in the same order, same settling rows).
class MetricsAccumulator {
 public:
  /// Copies the options (and their phase schedule): the only allocation.
  explicit MetricsAccumulator(MetricsOptions options);
  void add(const TraceRow& row) noexcept;
  std::size_t rows() const noexcept { return n_all_; }
  /// Throws std::invalid_argument when no row was added.
  Metrics finish() const;

  /// The first row from which a condition holds for more than `hold` rows in a row: its time.
  struct HoldSearch {
    std::size_t hold = 0;  ///< rows
    std::size_t run = 0;   ///< rows the condition has held up to the last one
    double run_start = 0;  ///< time of the run's first row [s]
    std::optional<double> found;
    void add(bool holds, double t) noexcept;
  };
  /// Sums of the rows of one phase (or of the whole run's span).
  struct Sums {
    std::size_t n = 0, n_moving = 0, n_slope = 0, n_outside = 0, n_slip = 0;
    double s1 = 0, s2 = 0, s3 = 0, sgs_moving = 0, sgs_slope = 0;
    double sp = 0, skf = 0, sincl = 0, sacc = 0, sgyr = 0, sroll = 0;
    double max_e1 = 0, max_e2 = 0, max_e3 = 0, max_kf = 0, max_incl = 0;
  };

 private:
  MetricsOptions o_;
  std::size_t n_all_ = 0;
  Sums run_;                                 ///< rows before the span end
  std::array<Sums, kRunPhaseCount> phase_{};  ///< with o_.phases
  double stop_overshoot_ = -1, stop_final_error_ = -1;
  HoldSearch stop_settling_, recovery_, reconvergence_;
  int push_state_ = 0;  ///< 0: before the first push, 1: in it, 2: after it
  double push_end_ = 0;  ///< time of the first row after the first push [s]
};

/// Metrics over the rows (at least one): a MetricsAccumulator fed every row. Without
/// options.phases, rows after the reference finished are included.
Metrics compute_metrics(const std::vector<TraceRow>& rows, const MetricsOptions& options);

}  // namespace sim
}  // namespace lpv_tracker
