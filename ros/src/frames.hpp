// The controller's frames through tf2 (docs/ros.md "Frames"), never blocking the control loop:
//   - the odometry frame (~odom_frame, REP-105 `odom`) is the frame of the odometry messages and
//     of everything the controller computes; a planner's path is transformed into it on receipt
//     with the latest transform tf has (no wait), or rejected naming the frame;
//   - an IMU's mounting is the rotation of tf base_frame <- the IMU's frame (the message's
//     frame_id, or ~imu_frame when empty), looked up without waiting and kept once found (a
//     mounting is static); samples are rejected while tf has none. An IMU in base_frame itself
//     is aligned (no lookup). The lever arm is not used (the estimators take the body's axes).
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "conversions.hpp"
#include "lpv_tracker/node/controller_core.hpp"
#include "lpv_tracker/node/path_reference.hpp"

namespace lpv_tracker {
namespace ros_layer {

inline Eigen::Quaterniond to_eigen(const geometry_msgs::Quaternion& q) {
  return Eigen::Quaterniond(q.w, q.x, q.y, q.z);
}

/// The mounting of a sensor whose frame has orientation q in the body frame: body = R sensor.
/// Aligned (the sample used as given) only for the exact identity; non-finite or zero q throws.
inline node::ImuMounting mounting_from(const geometry_msgs::Quaternion& q) {
  const Eigen::Quaterniond e = to_eigen(q);
  if (!std::isfinite(e.squaredNorm()) || e.squaredNorm() < 1e-12)
    throw std::invalid_argument("non-finite or zero rotation");
  node::ImuMounting m;
  m.aligned = q.x == 0.0 && q.y == 0.0 && q.z == 0.0 && q.w > 0.0;
  m.rotation = e.normalized().toRotationMatrix();
  return m;
}

/// The mountings of the IMU frames seen, each looked up in tf once (without waiting).
class ImuMountings {
 public:
  ImuMountings(const tf2_ros::Buffer& tf, std::string base_frame, std::string default_frame)
      : tf_(tf), base_(std::move(base_frame)), default_(std::move(default_frame)) {}

  /// The mounting of a message's frame_id (empty: ~imu_frame); known = false while tf has no
  /// transform, *error then says why (naming both frames).
  const node::ImuMounting& get(const std::string& frame_id, std::string* error) {
    const std::string& frame = frame_id.empty() ? default_ : frame_id;
    for (const auto& [name, mounting] : found_)
      if (name == frame) return mounting;
    if (frame == base_) return found_.emplace_back(frame, node::ImuMounting{}).second;
    std::string why;  // the latest transform, no wait (a static one is there from the start)
    if (!tf_.canTransform(base_, frame, ros::Time(0), &why)) {  // no exception per sample
      if (error) *error = "no IMU mounting " + base_ + " <- " + frame + " in tf: " + why;
      return unknown_;
    }
    try {
      const geometry_msgs::TransformStamped t = tf_.lookupTransform(base_, frame, ros::Time(0));
      return found_.emplace_back(frame, mounting_from(t.transform.rotation)).second;
    } catch (const std::exception& e) {  // tf2::TransformException, or a bad rotation
      if (error) *error = "no IMU mounting " + base_ + " <- " + frame + " in tf: " + e.what();
      return unknown_;
    }
  }

  /// At start: waits up to `timeout` of wall time (the clock may be simulated and stopped) for
  /// the mounting of ~imu_frame; false (and *error) if it did not come.
  bool wait_for_default(ros::WallDuration timeout, std::string* error) {
    const ros::WallTime end = ros::WallTime::now() + timeout;
    while (true) {
      if (get(default_, error).known) return true;
      if (ros::WallTime::now() >= end || !ros::ok()) return false;
      ros::WallDuration(0.01).sleep();
    }
  }

 private:
  const tf2_ros::Buffer& tf_;
  std::string base_, default_;
  std::vector<std::pair<std::string, node::ImuMounting>> found_;
  node::ImuMounting unknown_{false, false, Eigen::Matrix3d::Identity()};
};

/// A planner's path in `target` (the odometry frame): each pose's frame_id, or the path's when
/// empty, transformed by the latest transform tf has (no wait); t from `time_of(stamp)`.
/// Throws std::invalid_argument "path: poses[i]: ..." for an unnamed frame or one tf cannot
/// transform.
template <typename TimeOf>
std::vector<node::TimedPose> path_in_frame(const nav_msgs::Path& m, const std::string& target,
                                           const tf2_ros::Buffer& tf, TimeOf time_of) {
  std::vector<node::TimedPose> poses;
  poses.reserve(m.poses.size());
  std::string frame_of_t;  // the frame whose transform t holds
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < m.poses.size(); ++i) {
    const geometry_msgs::PoseStamped& ps = m.poses[i];
    const std::string& frame = ps.header.frame_id.empty() ? m.header.frame_id : ps.header.frame_id;
    const std::string at = "path: poses[" + std::to_string(i) + "]: ";
    if (frame.empty())
      throw std::invalid_argument(at + "no frame_id (neither the pose's nor the path's)");
    const auto& p = ps.pose.position;
    node::TimedPose out{time_of(ps.header.stamp), p.x, p.y, yaw_of(ps.pose.orientation)};
    if (frame != target) {
      if (frame != frame_of_t) {
        try {
          const auto tr = tf.lookupTransform(target, frame, ros::Time(0)).transform;
          t = Eigen::Translation3d(tr.translation.x, tr.translation.y, tr.translation.z) *
              to_eigen(tr.rotation).normalized();
        } catch (const tf2::TransformException& e) {
          throw std::invalid_argument(at + "no transform " + target + " <- " + frame +
                                      " in tf: " + e.what());
        }
        frame_of_t = frame;
      }
      const Eigen::Vector3d q = t * Eigen::Vector3d(p.x, p.y, p.z);
      const Eigen::Quaterniond r(t.rotation() * to_eigen(ps.pose.orientation).normalized());
      geometry_msgs::Quaternion rq;
      rq.w = r.w(), rq.x = r.x(), rq.y = r.y(), rq.z = r.z();
      out.x = q.x(), out.y = q.y(), out.psi = yaw_of(rq);
    }
    poses.push_back(out);
  }
  return poses;
}

}  // namespace ros_layer
}  // namespace lpv_tracker
