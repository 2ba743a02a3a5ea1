// The plant side of the wiring layer (wiring.hpp is the controller side): a scenario turned into
// the ODE plant, its IMU model and its disturbances, the same for sim::ClosedLoop and the ROS
// plant node, so that both simulate identical physics and IMU noise for a seed.
#pragma once

#include <cstdint>

#include "lpv_tracker/diff_drive.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/sim/robot_params.hpp"

namespace lpv_tracker {
namespace sim {

/// The IMU model's noise seed for a scenario seed (the plant's ODE seed): decorrelated from it.
constexpr std::uint64_t imu_seed(std::uint64_t scenario_seed) noexcept {
  return scenario_seed ^ 0x9E3779B97F4A7C15ull;
}

/// Wheel radius, track and wheel speed limit of the robot (validated).
DiffDriveConfig<double> diff_drive_config(const RobotParams& robot);

/// The run's length [s]: the scenario's duration, or its reference's when that is 0.
double run_duration(const io::Scenario& scenario);

struct PlantRig {
  /// The robot at the reference start plus scenario.initial_offset, ODE seeded with
  /// scenario.seed, the IMU with imu_seed(scenario.seed), every disturbance scheduled.
  explicit PlantRig(const io::Scenario& scenario);

  Plant plant;
  ImuModel imu;
  DiffDriveConfig<double> diff_drive;
  double duration = 0;  ///< run_duration(scenario) [s]
};

}  // namespace sim
}  // namespace lpv_tracker
