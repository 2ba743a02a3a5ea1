#include "lpv_tracker/sim/plant_rig.hpp"

#include "lpv_tracker/reference_trajectory.hpp"

namespace lpv_tracker {
namespace sim {

DiffDriveConfig<double> diff_drive_config(const RobotParams& robot) {
  DiffDriveConfig<double> c;
  c.wheel_radius = robot.wheel_radius;
  c.track_width = robot.track;
  c.max_wheel_speed = robot.wheel_max_speed;
  c.validate();
  return c;
}

double run_duration(const io::Scenario& s) {
  return s.duration > 0 ? s.duration : ReferenceTrajectory<double>(s.reference).duration();
}

PlantRig::PlantRig(const io::Scenario& s)
    : plant(s.robot, s.terrain, s.plant_config(), s.robot_start(), s.seed),
      imu(s.imu, plant.config().gravity, imu_seed(s.seed)),
      diff_drive(diff_drive_config(s.robot)),
      duration(run_duration(s)) {
  for (const Disturbance& d : s.disturbances) plant.schedule(d);
}

}  // namespace sim
}  // namespace lpv_tracker
