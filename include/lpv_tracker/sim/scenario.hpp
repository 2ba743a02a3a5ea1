// A simulation scenario: everything a closed-loop run needs besides the controller choice.
// Filled from a scenario YAML file by io::load_scenario_file (scenario_file.hpp); plain data.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/kalman_pitch_filter.hpp"
#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/sim/robot_params.hpp"
#include "lpv_tracker/sim/terrain.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace sim {

struct Scenario {
  std::string name;    ///< e.g. "paper_ramps"
  std::string source;  ///< the file it was loaded from (for messages)

  RobotParams robot;
  Terrain terrain;
  PlantConfig plant;
  ImuParams imu;
  ReferenceTrajectoryConfig<double> reference;
  /// Robot start relative to the reference start, in the reference's start frame: along-track
  /// [m], left [m], yaw [rad]. A non-zero offset shows the convergence from an initial error.
  Pose2<double> initial_offset{};
  std::vector<Disturbance> disturbances;

  double control_dt = 0.01;  ///< controller period [s], a whole multiple of plant.physics_dt
  double duration = 0.0;     ///< simulated time [s]; 0 = the reference's duration
  std::uint64_t seed = 1;    ///< seeds the IMU noise and ODE
  /// The pitch filter's parameters (eq. 25) as the controller would be configured.
  KalmanPitchConfig<double> kalman{};
  double max_tilt = 1.0471975511965976;  ///< tilt-compensation clamp [rad] (60 deg)

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    robot.validate();
    terrain.validate();
    plant.validate();
    imu.validate();
    reference.validate();
    kalman.validate();
    for (const Disturbance& d : disturbances) d.validate();
    if (!std::isfinite(control_dt) || control_dt <= 0.0)
      throw std::invalid_argument("Scenario.control_dt: must be finite and > 0 [s]");
    const double ratio = control_dt / plant.physics_dt;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio || std::round(ratio) < 1.0)
      throw std::invalid_argument(
          "Scenario.control_dt: must be a whole multiple of plant.physics_dt [s]");
    if (!std::isfinite(duration) || duration < 0.0)
      throw std::invalid_argument("Scenario.duration: must be finite and >= 0 [s]");
    if (!std::isfinite(initial_offset.x) || !std::isfinite(initial_offset.y) ||
        !std::isfinite(initial_offset.psi))
      throw std::invalid_argument("Scenario.initial_offset: must be finite");
    if (!(max_tilt > 0.0) || !(max_tilt < 1.5707963267948966))
      throw std::invalid_argument("Scenario.max_tilt: must be in (0, pi/2) [rad]");
  }
};

}  // namespace sim
}  // namespace lpv_tracker
