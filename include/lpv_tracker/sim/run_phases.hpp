// The phases of a run (docs/outputs.md "Phases"), from the scenario alone: the reference's
// segments and speed ramps, the terrain under the reference path and the disturbance times,
// never thresholds on the tracking errors. Each instant of [0, duration) is in exactly one
// phase; where several apply, the first of this priority wins:
//   push      [time, time + push duration + push_settle] of each disturbance
//   startup   [0, start_stop_time + startup_settle]
//   stop      [reference end - start_stop_time, reference end + stop_settle]
//   after_stop  later rows (the robot parked; in no metric)
//   crease    the reference within crease_distance (along the path) of a slope change
//   speed_change  a v_r0 ramp between segments (speed_transition_time)
//   slope     constant v_r0 on a constant slope steeper than slope_threshold
//   flat_turn  an arc segment on flat ground
//   flat_straight  a line segment on flat ground
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lpv_tracker/io/scenario_file.hpp"

namespace lpv_tracker {
namespace sim {

enum class RunPhase : std::uint8_t {
  startup,
  slope,
  crease,
  speed_change,
  flat_turn,
  flat_straight,
  push,
  stop,
  after_stop,
};
inline constexpr std::size_t kRunPhaseCount = 9;

/// "startup", "slope", ... (the keys of metrics.json "phases").
const char* to_string(RunPhase phase) noexcept;
/// Every phase, in enum order.
const std::array<RunPhase, kRunPhaseCount>& all_run_phases() noexcept;

struct PhaseOptions {
  double startup_settle = 3.0;       ///< start-up lasts this long after the start ramp [s]
  double stop_settle = 3.0;          ///< the stop phase lasts this long after the reference [s]
  double push_settle = 3.0;          ///< the push phase lasts this long after the push [s]
  double crease_distance = 0.2;      ///< half-width of a crease phase along the path [m]
  double slope_threshold = 0.0349066;  ///< steeper than this is a slope [rad] (2 deg)
  double crease_min_change = 0.00872665;  ///< a slope change of at least this [rad] (0.5 deg)
  double path_step = 0.005;          ///< terrain sampling step along the reference path [m]
  double time_step = 0.01;           ///< resolution of the phase boundaries [s]

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

struct PhaseInterval {
  double t0 = 0, t1 = 0;  ///< [t0, t1) [s]
  RunPhase phase = RunPhase::flat_straight;
};

struct PhaseSchedule {
  double reference_end = 0;               ///< the reference's duration [s]
  std::vector<PhaseInterval> intervals;   ///< contiguous, sorted, covering [0, duration)
  std::vector<double> crease_arc_lengths;  ///< slope changes along the reference path [m]

  /// The phase at time t [s] (the last interval for t beyond the end).
  RunPhase at(double t) const noexcept;
  /// Total time in `phase` [s].
  double time_in(RunPhase phase) const noexcept;
};

/// The phases of `scenario` over [0, scenario.duration). Throws std::invalid_argument on bad
/// options.
PhaseSchedule run_phases(const io::Scenario& scenario, const PhaseOptions& options = {});

}  // namespace sim
}  // namespace lpv_tracker
