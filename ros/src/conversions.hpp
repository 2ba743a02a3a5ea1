// Conversions between ROS messages and the plain data of the ROS-free controller core
// (lpv_tracker/node/controller_core.hpp): stamps, odometry, IMU, tracking status, diagnostics,
// path poses. Angles follow docs/design.md section 2 (yaw psi, pitch theta > 0 nose up).
#pragma once

#include <diagnostic_updater/DiagnosticStatusWrapper.h>
#include <geometry_msgs/Quaternion.h>
#include <lpv_tracker/TrackingStatus.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/Imu.h>
#include <tf2/utils.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "lpv_tracker/node/controller_core.hpp"

namespace lpv_tracker {
namespace ros_layer {

inline node::Stamp to_stamp(const ros::Time& t) noexcept {
  return static_cast<node::Stamp>(t.toNSec());
}

/// Never throws (ros::Time's range check): a stamp outside [0, ros::TIME_MAX] is clamped.
inline ros::Time to_ros_time(node::Stamp s) noexcept {
  constexpr node::Stamp kMax = 4294967295LL * 1000000000LL + 999999999LL;
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(s < 0 ? 0 : s > kMax ? kMax : s));
  return t;
}

/// Yaw psi [rad] of an orientation (heading of body x in the ground plane).
inline double yaw_of(const geometry_msgs::Quaternion& q) { return tf2::getYaw(q); }

/// Pitch theta = asin(x_b . z_world) [rad], positive nose up (the plant's definition).
inline double pitch_of(const geometry_msgs::Quaternion& q) {
  const Eigen::Matrix3d R = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
  return std::asin(std::max(-1.0, std::min(1.0, R(2, 0))));
}

/// The orientation of heading psi [rad] on level ground.
inline geometry_msgs::Quaternion quaternion_from_yaw(double psi) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(psi / 2);
  q.w = std::cos(psi / 2);
  return q;
}

inline bool finite3(double a, double b, double c) {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

inline node::OdometrySample to_sample(const nav_msgs::Odometry& m) {
  const auto& q = m.pose.pose.orientation;
  const auto& pos = m.pose.pose.position;
  const auto& tw = m.twist.twist;
  node::OdometrySample s;
  s.stamp = to_stamp(m.header.stamp);
  s.finite = finite3(pos.x, pos.y, pos.z) && finite3(q.x, q.y, q.z) && std::isfinite(q.w) &&
             finite3(tw.linear.x, tw.linear.y, tw.linear.z) &&
             finite3(tw.angular.x, tw.angular.y, tw.angular.z) &&
             (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w) > 1e-12;
  if (s.finite) {
    s.pose = {pos.x, pos.y, yaw_of(q)};
    s.pitch = pitch_of(q);
    s.speed = tw.linear.x;  // the encoders' speed (diff_drive_controller's twist)
  }
  return s;
}

inline node::StampedImu to_sample(const sensor_msgs::Imu& m) {
  node::StampedImu s;
  s.stamp = to_stamp(m.header.stamp);
  const auto& a = m.linear_acceleration;
  const auto& w = m.angular_velocity;
  s.sample.specific_force = {a.x, a.y, a.z};
  s.sample.angular_rate = {w.x, w.y, w.z};
  return s;
}

/// Every field but header.frame_id.
inline void to_msg(const node::TrackingStatusData& d, lpv_tracker::TrackingStatus& s) {
  s.header.stamp = to_ros_time(d.stamp);
  s.e1 = d.e1;
  s.e2 = d.e2;
  s.e3 = d.e3;
  s.x_r = d.x_r;
  s.y_r = d.y_r;
  s.psi_r = d.psi_r;
  s.v_r0 = d.v_r0;
  s.omega_r = d.omega_r;
  s.reference_time = d.reference_time;
  s.v_r = d.v_r;
  s.p = d.p;
  s.v_cmd = d.v_cmd;
  s.omega_cmd = d.omega_cmd;
  s.pitch = d.pitch;
  s.bias = d.bias;
  s.pitch_kf = d.pitch_kf;
  s.pitch_accel = d.pitch_accel;
  s.pitch_gyro = d.pitch_gyro;
  s.status = d.status;
  s.param_clamped = d.param_clamped;
  s.tilt_clamped = d.tilt_clamped;
  s.outside_polytope = d.outside_polytope;
  s.odom_stale = d.odom_stale;
  s.imu_stale = d.imu_stale;
  s.input_invalid = d.input_invalid;
  s.reference_finished = d.reference_finished;
  s.no_reference = d.no_reference;
  s.step = d.step;
  s.diagnostics_published = d.diagnostics_published;
  s.command_limited = d.command_limited;
  s.pose_jump = d.pose_jump;
  s.tracking_error_exceeded = d.tracking_error_exceeded;
  s.reference_end_stop = d.reference_end_stop;
  s.cmd_published = d.cmd_published;
  s.stamp_zero = d.stamp_zero;
  s.imu_out_of_range = d.imu_out_of_range;
  s.imu_mounting_unknown = d.imu_mounting_unknown;
  s.paths_rejected = d.paths_rejected;
  s.imu_time_resets = d.imu_time_resets;
}

/// Level, message and values in key order; name and hardware_id are left as they are.
inline void to_msg(const node::InputsDiagnostic& d,
                   diagnostic_updater::DiagnosticStatusWrapper& s) {
  s.clear();
  s.summary(static_cast<unsigned char>(d.level), d.message);
  s.addf("odom_age [s]", "%.4f", d.odom_age);
  s.addf("imu_age [s]", "%.4f", d.imu_age);
  s.add("invalid odom messages", d.invalid_odom);
  s.add("invalid imu messages", d.invalid_imu);
  s.add("zero commands", d.zero_commands);
  s.add("imu gaps coasted", d.imu_gaps);
  s.add("imu time resets (stamp before the previous)", d.imu_time_resets);
  s.add("out-of-order odom dropped", d.odom_out_of_order);
  s.add("out-of-order imu dropped", d.imu_out_of_order);
  s.add("imu beyond accel_range / gyro_range rejected", d.imu_out_of_range);
  s.add("imu of unknown mounting rejected", d.imu_mounting_unknown);
  s.add("paths rejected", d.paths_rejected);
  s.add("zero stamps ignored", d.zero_stamps);
  if (d.path_error[0] != '\0') s.add("last path rejected", std::string(d.path_error));
}

inline void to_msg(const node::ControlDiagnostic& d, const char* controller,
                   diagnostic_updater::DiagnosticStatusWrapper& s) {
  s.clear();
  s.summary(static_cast<unsigned char>(d.level), d.message);
  s.add("controller", std::string(controller));
  s.add("parameter clamped steps", d.param_clamped);
  s.add("tilt clamped steps", d.tilt_clamped);
  s.add("outside polytope steps", d.outside_polytope);
  s.add("control steps", d.steps);
  s.add("limited steps", d.limited);
  s.add("gate stop steps", d.gate_stops);
  s.addf("pose jump [m]", "%.3f", d.jump_distance);
}

}  // namespace ros_layer
}  // namespace lpv_tracker
