// The FollowPath action server of lpv_tracker_controller (lpv_tracker/FollowPath.action,
// docs/ros.md "FollowPath action"): an actionlib::ActionServer whose decisions are all in the
// ROS-free FollowPathGoals (lpv_tracker/node/follow_path_goals.hpp). This adapter converts a
// goal's path into the odometry frame through the same function as the topic input
// (frames.hpp path_in_frame; its stamps relative to the first pose's), maps the goal handles to
// the supervisor's ids and its results and feedback to the action's messages.
//
// Callbacks run on the node's callback queue (ros::spin, one thread), between control steps.
#pragma once

#include <actionlib/server/action_server.h>
#include <lpv_tracker/FollowPathAction.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "conversions.hpp"
#include "frames.hpp"
#include "lpv_tracker/node/controller_core.hpp"
#include "lpv_tracker/node/follow_path_goals.hpp"

namespace lpv_tracker {
namespace ros_layer {

class FollowPathServer {
 public:
  using Server = actionlib::ActionServer<lpv_tracker::FollowPathAction>;
  using GoalHandle = Server::GoalHandle;
  /// Called with a goal's path as sent and as taken (odometry frame), e.g. to publish it.
  using OnAccepted = std::function<void(const nav_msgs::Path&, const node::PathReference&)>;

  FollowPathServer(ros::NodeHandle& nh, node::ControllerCore& core, const tf2_ros::Buffer& tf,
                   std::string odom_frame, double feedback_period, OnAccepted on_accepted)
      : goals_(core, feedback_period),
        tf_(tf),
        odom_frame_(std::move(odom_frame)),
        on_accepted_(std::move(on_accepted)),
        server_(nh, "follow_path", [this](GoalHandle gh) { on_goal(gh); },
                [this](GoalHandle gh) { on_cancel(gh); }, /*auto_start=*/false) {
    server_.start();
  }

  /// After every control step: feedback, and the current goal's end.
  void on_step(const node::ControlStep& step) {
    if (!current_) return;
    const node::FollowPathGoals::StepEvents e = goals_.on_step(step);
    if (e.feedback) current_->publishFeedback(to_msg(*e.feedback));
    if (e.finished) finish(*e.finished);
  }

  /// A path on ~reference_topic replaced the reference: the current goal is aborted.
  void on_topic_path() {
    if (const auto r = goals_.on_topic_path()) finish(*r);
  }

 private:
  void on_goal(GoalHandle gh) {
    const std::uint64_t id = ++next_id_;
    const lpv_tracker::FollowPathGoal& g = *gh.getGoal();
    const ros::Time now_ros = ros::Time::now();
    const node::Stamp now = to_stamp(now_ros);
    std::vector<node::TimedPose> poses;
    try {  // the topic input's conversion; times relative to the first pose's stamp (unset: NaN)
      const node::Stamp first = g.path.poses.empty() ? 0 : to_stamp(g.path.poses[0].header.stamp);
      poses = path_in_frame(g.path, odom_frame_, tf_, [first](const ros::Time& s) {
        return s.isZero() ? NAN : node::to_seconds(to_stamp(s) - first);
      });
    } catch (const std::invalid_argument& e) {  // no frame, no transform
      reject(gh, node::FollowPathGoals::reject(id, node::GoalCode::invalid_path, e.what()));
      return;
    }
    node::FollowPathOptions o;
    o.on_reference_end = g.on_reference_end;
    o.speed_scale = g.speed_scale;
    o.max_speed = g.max_speed;
    node::FollowPathGoals::Submission s = goals_.submit(id, std::move(poses), o, now);
    if (!s.accepted) {
      reject(gh, s.rejection);
      return;
    }
    if (s.preempted) finish(*s.preempted);  // the goal it replaced: PREEMPTED
    gh.setAccepted();
    current_ = gh;
    ROS_INFO("lpv_tracker_controller: follow_path goal %s accepted: %zu poses, %.2f m over %.2f s",
             gh.getGoalID().id.c_str(), g.path.poses.size(), s.path->length(),
             s.path->end_time() - s.path->start_time());
    if (on_accepted_) on_accepted_(g.path, *s.path);
  }

  void on_cancel(GoalHandle gh) {
    if (current_ && gh == *current_ && goals_.cancel(goals_.current()))
      ROS_INFO("lpv_tracker_controller: follow_path goal %s canceled: stopping at the limits",
               gh.getGoalID().id.c_str());
  }

  void reject(GoalHandle& gh, const node::GoalResultData& r) {
    ROS_WARN("lpv_tracker_controller: follow_path goal %s %s", gh.getGoalID().id.c_str(),
             r.message.c_str());
    gh.setRejected(to_msg(r), r.message);
  }

  /// The current goal's end (r.id is always the current goal's).
  void finish(const node::GoalResultData& r) {
    if (!current_) return;
    GoalHandle gh = *current_;
    current_.reset();
    const lpv_tracker::FollowPathResult msg = to_msg(r);
    switch (r.code) {
      case node::GoalCode::succeeded:
        ROS_INFO("lpv_tracker_controller: follow_path goal %s %s", gh.getGoalID().id.c_str(),
                 r.message.c_str());
        gh.setSucceeded(msg, r.message);
        return;
      case node::GoalCode::preempted:
      case node::GoalCode::canceled:  // PREEMPTED status (it was active)
        gh.setCanceled(msg, r.message);
        return;
      default:
        ROS_ERROR("lpv_tracker_controller: follow_path goal %s %s", gh.getGoalID().id.c_str(),
                  r.message.c_str());
        gh.setAborted(msg, r.message);
    }
  }

  static lpv_tracker::FollowPathResult to_msg(const node::GoalResultData& r) {
    lpv_tracker::FollowPathResult m;
    m.code = static_cast<std::uint8_t>(r.code);
    m.message = r.message;
    return m;
  }

  static lpv_tracker::FollowPathFeedback to_msg(const node::GoalFeedbackData& f) {
    lpv_tracker::FollowPathFeedback m;
    m.s = f.s;
    m.length = f.length;
    m.fraction = f.fraction;
    m.time = f.time;
    m.duration = f.duration;
    m.e1 = f.e1;
    m.e2 = f.e2;
    m.e3 = f.e3;
    m.v = f.v;
    m.omega = f.omega;
    m.time_scale = f.time_scale;
    m.max_velocity = f.max_velocity;
    m.max_angular_velocity = f.max_angular_velocity;
    m.max_acceleration = f.max_acceleration;
    m.max_angular_acceleration = f.max_angular_acceleration;
    m.command_limited = f.command_limited;
    m.canceling = f.canceling;
    return m;
  }

  node::FollowPathGoals goals_;
  const tf2_ros::Buffer& tf_;
  std::string odom_frame_;
  OnAccepted on_accepted_;
  Server server_;
  std::optional<GoalHandle> current_;
  std::uint64_t next_id_ = 0;
};

}  // namespace ros_layer
}  // namespace lpv_tracker
