// The odometry the plant node publishes on `odom`, chosen by ~odom_source with the semantics of
// lpv_sim's --pose-source (src/sim/closed_loop.cpp):
//   truth        the plant's true 3D pose and body twist           (--pose-source truth)
//   wheels       wheel odometry from the simulated encoders (the hinge angles), the planar
//                model of eq. (1): ground distance = wheel distance (--pose-source odometry)
//   wheels_tilt  the same corrected for the inclination, eq. (5): ground distance = wheel
//                distance x cos(theta_hat), dz = wheel distance x sin(theta_hat)
//                                                                   (--pose-source odometry-tilt)
// theta_hat is the pitch of a Kalman filter (eqs. 23-25) on the IMU samples the node publishes,
// set up as lpv_sim's default one: q default, R from the scenario's accelerometer noise
// (eq. 25), started at the true initial pitch, IMU gaps over 0.05 s coasted (ImuSampleTiming).
// The odometry believes the wheel radius and track of the robot file times
// diff_drive_controller's wheel_radius_multiplier / wheel_separation_multiplier (1: the true
// ones), so a miscalibrated base can be simulated.
// The wheel odometry starts at the true pose and wheel angles of t = 0 and is updated once per
// control instant after that instant's IMU samples, as sim::ClosedLoop's, so in lockstep the
// controller sees the poses lpv_sim's controller sees. No ROS here: plain data in, pose out.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "lpv_tracker/imu_sample_timing.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/sim/wiring.hpp"
#include "lpv_tracker/wheel_odometry.hpp"

namespace lpv_tracker {
namespace ros_layer {

enum class OdomSource { truth, wheels, wheels_tilt };

/// ~odom_source's value (Params::read has checked it is one of the three).
inline OdomSource parse_odom_source(const std::string& s) {
  return s == "wheels" ? OdomSource::wheels
                       : s == "wheels_tilt" ? OdomSource::wheels_tilt : OdomSource::truth;
}

/// A pose in the odom frame with its body twist (FLU) [m, m/s, rad/s].
struct OdometryOutput {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
};

class SimulatedOdometry {
 public:
  /// `start`: the plant's state at t = 0; the multipliers scale the robot file's wheel radius
  /// and track for the odometry (> 0).
  SimulatedOdometry(OdomSource source, const io::Scenario& s, const sim::PlantState& start,
                    double imu_period, double radius_multiplier = 1.0,
                    double separation_multiplier = 1.0)
      : source_(source),
        radius_(s.robot.wheel_radius * radius_multiplier),
        track_(s.robot.track * separation_multiplier),
        odometry_(config(source, radius_, track_)),
        estimators_(sim::make_estimators(estimator_spec(s, start.pitch))),
        timing_(sim::imu_timing_config(kImuGapTimeout, imu_period)),
        theta_hat_(start.pitch) {
    odometry_.reset({start.position.x(), start.position.y(), start.position.z(), start.yaw},
                    start.left.angle, start.right.angle);
  }

  OdomSource source() const noexcept { return source_; }

  /// One IMU sample, in the order published (only wheels_tilt uses them).
  void on_imu(const sim::StampedImuSample& m) noexcept {
    if (source_ != OdomSource::wheels_tilt) return;
    estimators_.update(m.measured, timing_.next(m.time));
    theta_hat_ = estimators_.kalman.estimate().pitch;
  }

  /// The odometry of instant st (after its IMU samples). A wheel update that would be
  /// non-finite is skipped (the pose is held) and counted in rejected().
  OdometryOutput update(const sim::PlantState& st) noexcept {
    OdometryOutput o;
    if (source_ == OdomSource::truth) {
      o.position = st.position;
      o.orientation = st.orientation;
      o.linear = st.velocity_body;
      o.angular = st.angular_velocity_body;
      return o;
    }
    if (!odometry_.update_angles(st.left.angle, st.right.angle, theta_hat_)) ++rejected_;
    const TiltedPose<double>& q = odometry_.pose();
    o.position = {q.x, q.y, q.z};
    // Heading psi; wheels_tilt also the pitch it corrected for (theta > 0 nose up:
    // body x = (cos th cos psi, cos th sin psi, sin th)), wheels none (planar, as
    // diff_drive_controller's odometry).
    const double pitch = source_ == OdomSource::wheels_tilt ? theta_hat_ : 0.0;
    o.orientation = Eigen::AngleAxisd(q.psi, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY());
    // Body twist from the encoder rates: v = r (w_l + w_r) / 2, omega = r (w_r - w_l) / b.
    o.linear.x() = radius_ * (st.left.speed + st.right.speed) / 2.0;
    o.angular.z() = radius_ * (st.right.speed - st.left.speed) / track_;
    return o;
  }

  /// The inclination the tilt correction uses [rad] (wheels_tilt; else the initial pitch).
  double theta_hat() const noexcept { return theta_hat_; }
  /// Wheel updates skipped as non-finite.
  std::uint64_t rejected() const noexcept { return rejected_; }

 private:
  static constexpr double kImuGapTimeout = 0.05;  ///< [s] sim::ClosedLoopOptions' default

  static WheelOdometryConfig<double> config(OdomSource source, double radius, double track) {
    WheelOdometryConfig<double> c;
    c.wheel_radius = radius;
    c.track_width = track;
    c.tilt_correction = source == OdomSource::wheels_tilt;
    return c;
  }

  static sim::EstimatorSpec estimator_spec(const io::Scenario& s, double pitch0) {
    sim::EstimatorSpec e;
    e.kalman.r = sim::kalman_r_from_accel_noise(s.imu.accel_noise_std);  // eq. (25), as lpv_sim
    e.initial_pitch = pitch0;
    return e;
  }

  OdomSource source_;
  double radius_, track_;  ///< what the odometry believes [m]
  WheelOdometry<double> odometry_;
  sim::Estimators estimators_;
  ImuSampleTiming<double> timing_;
  double theta_hat_;
  std::uint64_t rejected_ = 0;
};

}  // namespace ros_layer
}  // namespace lpv_tracker
