// Strict loader of scenario files (config/scenarios/*.yaml): robot file, terrain, reference
// trajectory, IMU, rates, disturbances, IMU faults (`faults`, into Scenario::imu.faults),
// duration, seed and the robot's initial pose offset.
// Unknown or missing keys, wrong types and non-finite numbers are errors naming the file and
// the key path (e.g. "terrain.strips[0].sections[1].slope_deg"). The key list, with units, is
// the comment block of config/scenarios/paper_ramps.yaml.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lpv_tracker/command_limiter.hpp"
#include "lpv_tracker/io/config_error.hpp"
#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/sim/robot_params.hpp"
#include "lpv_tracker/sim/terrain.hpp"
#include "lpv_tracker/slope_governor.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace io {

struct Scenario {
  std::string file;        ///< the scenario file as given
  std::string name;        ///< file name without directory and extension
  std::string robot_file;  ///< the robot file, resolved against the scenario's directory
  sim::RobotParams robot;
  sim::Terrain terrain;
  ReferenceTrajectoryConfig<double> reference;
  /// Robot start relative to the reference start, in the reference start frame
  /// (x forward, y left [m], psi [rad]).
  Pose2<double> initial_offset{};
  sim::ImuParams imu;         ///< includes the injected faults of the `faults` list
  double physics_dt = 0.001;  ///< [s]
  double control_dt = 0.01;   ///< [s], a whole multiple of physics_dt
  /// Optional `physics.friction_normal` (lcp | contact_law | previous_step, the default):
  /// PlantConfig::friction_normal.
  sim::PlantConfig::FrictionNormal friction_normal =
      sim::PlantConfig::FrictionNormal::previous_step;
  /// Optional `physics.friction_iterations` (0 to 20, default 0):
  /// PlantConfig::friction_iterations.
  int friction_iterations = 0;
  double duration = 10.0;     ///< simulated time [s]
  std::uint64_t seed = 1;
  std::vector<sim::Disturbance> disturbances;  ///< sorted by time
  /// Optional `command_limits` (diff_drive_controller's names): applied to the controller's
  /// command by sim::ClosedLoop (lpv_sim); every limit off unless set.
  CommandLimits<double> command_limits{};
  /// Optional `governor` section: the slope speed governor (slope_governor.hpp), off unless
  /// `governor.enabled` (or lpv_sim --governor on). Its robot fields come from the robot file,
  /// its friction defaults to min(wheels.friction, terrain.ground_friction).
  bool governor_enabled = false;
  SlopeGovernorConfig<double> governor{};

  /// PlantConfig with this scenario's physics_dt, friction_normal and friction_iterations
  /// (other fields default).
  sim::PlantConfig plant_config() const;
  /// The reference start composed with initial_offset (world x, y [m], psi [rad]).
  Pose2<double> robot_start() const;
};

/// Reads and validates a scenario file and the robot file it names. Throws ConfigError.
Scenario load_scenario_file(const std::string& path);

/// Why a run of `duration` [s] breaks a work bound of io/file_limits.hpp (duration range, the
/// control period longer than the run, too many physics or control steps or IMU samples), or ""
/// when it does not. The loader checks the file's duration with it; lpv_sim its --duration.
std::string run_length_problem(double duration, double physics_dt, double control_dt,
                               double imu_rate_hz);

/// Why an ODE step of `physics_dt` [s] does not fit a scenario's other rates (out of the range
/// of rates.physics_dt, control period or IMU period not a whole multiple of it, too many
/// physics steps per control step, or run_length_problem), or "" when it fits: lpv_sim checks
/// its --physics-dt with it.
std::string physics_dt_problem(double physics_dt, double control_dt, double imu_rate_hz,
                               double duration);

/// How the reference path sits on the terrain (sampled along the reference in time).
struct PathTerrainReport {
  double max_abs_slope = 0.0;          ///< largest |inclination| met along the path [rad]
  double min_compensated_speed = 0.0;  ///< min of v_r0 / cos(inclination) [m/s]
  double max_compensated_speed = 0.0;  ///< max of v_r0 / cos(inclination) [m/s]
  double max_abs_slope_on_arcs = 0.0;  ///< largest |inclination| under the arc segments [rad]
  /// Smallest lateral distance [m] from the path to a change of surface height across it
  /// (an edge the robot could fall off), searched up to `search_width` on each side.
  double min_lateral_support = 0.0;
  double time_at_min_support = 0.0;  ///< reference time of that sample [s]
};

/// At most this many reference samples in analyse_path_on_terrain() (bounded work: each
/// sample queries the terrain up to 200 times across the path).
inline constexpr double kMaxPathSamples = 5000;

/// Samples the reference every dt [s] (or span / kMaxPathSamples when that is coarser) over
/// the simulated span, min(reference duration, scenario.duration), and queries the terrain
/// under the path. The polytope check of docs/design.md section 5 is
/// min/max_compensated_speed inside [p_min, p_max]. search_width = 0 skips the lateral search
/// (min_lateral_support is then 0), which is most of the work: lpv_sim's check of the plan.
PathTerrainReport analyse_path_on_terrain(const Scenario& scenario, double dt = 0.02,
                                          double search_width = 1.0);

}  // namespace io
}  // namespace lpv_tracker
