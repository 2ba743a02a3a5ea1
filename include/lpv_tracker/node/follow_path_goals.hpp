// The FollowPath action's decisions without ROS (lpv_tracker_controller's action server is a
// thin adapter around it; docs/ros.md "FollowPath action"): goal validation, re-timing,
// progress feedback, and the state machine of preemption, cancel and the goal's end, over the
// ControllerCore that runs the control loop.
//
//   - A goal is a path (poses in the odometry frame, times relative to any origin) plus
//     options. Its options are checked first (invalid_options), then its poses (empty, fewer
//     than two, non-finite, stamps neither increasing nor all alike: invalid_path, naming the
//     pose). An accepted goal's path starts at its acceptance (ControllerCore::path_start_time:
//     the newest odometry's time). A timed one (increasing stamps): times shifted so that the
//     first pose is then, divided by speed_scale, and stretched further so that no segment is
//     faster than max_speed [m/s]. An untimed one (every stamp alike or unset, a planner's):
//     time-parameterised by the core as a topic path is (make_path_reference), its velocity
//     bound times speed_scale (at most 1: the bound is already within the command limits) and
//     at most max_speed.
//   - A new goal accepted while one is active or canceling preempts it (result preempted). The
//     new reference starts from the current command: the command limits keep their state across
//     references, so the command never jumps beyond the acceleration limits.
//   - Cancel: the robot stops at the command limits (the core's halt()); the result canceled
//     comes with the first step whose command is zero.
//   - The goal ends succeeded once the path's end is reached (on_reference_end stop: and the
//     command is zero; hold: at once, the robot keeps holding the end pose), or aborted when
//     the plausibility gate stops the robot (pose_jump, tracking_error; the robot is halted), or
//     replaced when a path on the reference topic takes over.
//   - Feedback after a step, at most every feedback_period of stamp time (0: every step).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lpv_tracker/node/command_safety.hpp"
#include "lpv_tracker/node/controller_core.hpp"
#include "lpv_tracker/node/path_reference.hpp"

namespace lpv_tracker {
namespace node {

/// A goal's result code; the values are those of FollowPath.action's result constants.
enum class GoalCode : std::uint8_t {
  succeeded = 0,        ///< the path's end reached (stop: and stopped)
  preempted = 1,        ///< replaced by a new goal
  canceled = 2,         ///< canceled: stopped at the command limits
  replaced = 3,         ///< a path on the reference topic took over
  pose_jump = 4,        ///< aborted: the pose-jump gate latched; stopping
  tracking_error = 5,   ///< aborted: tracking error beyond the gate's bounds; stopping
  invalid_path = 6,     ///< rejected: empty, non-finite, stamps, frame or transform
  invalid_options = 7,  ///< rejected: a bad option (named)
};

const char* to_string(GoalCode c) noexcept;

/// The goal's options; zero / empty values mean "the default".
struct FollowPathOptions {
  std::string on_reference_end;  ///< "" = the node's ~on_reference_end, else stop | hold
  double speed_scale = 0.0;      ///< 0 = 1: the path's times divided by it, in (0, 10]
  double max_speed = 0.0;        ///< [m/s], 0 = none: no segment faster than this
};

struct GoalResultData {
  std::uint64_t id = 0;
  GoalCode code = GoalCode::succeeded;
  std::string message;
};

/// Progress along the current goal's path and the state of the command.
struct GoalFeedbackData {
  std::uint64_t id = 0;
  Stamp stamp = 0;            ///< the step's
  double s = 0, length = 0;   ///< [m] along the path, and its length
  double fraction = 0;        ///< s / length (1 for a path of zero length at its end)
  double time = 0, duration = 0;  ///< [s] since the path's start, and its duration
  double e1 = 0, e2 = 0, e3 = 0;  ///< eq. (6) [m, m, rad]
  double v = 0, omega = 0;        ///< the command [m/s, rad/s]
  double time_scale = 1;  ///< timed: the times were divided by this; untimed: speed factor
  /// The limits in force [m/s, rad/s, m/s^2, rad/s^2]; 0 = none on that axis.
  double max_velocity = 0, max_angular_velocity = 0;
  double max_acceleration = 0, max_angular_acceleration = 0;
  bool command_limited = false;  ///< a limit bound in this step
  bool canceling = false;        ///< stopping after a cancel
};

enum class GoalPhase { idle, active, canceling };

class FollowPathGoals {
 public:
  /// feedback_period [s] >= 0 (std::invalid_argument naming it).
  FollowPathGoals(ControllerCore& core, double feedback_period);

  struct Submission {
    bool accepted = false;
    GoalResultData rejection;                 ///< when not accepted
    std::optional<GoalResultData> preempted;  ///< the goal it replaced
    const PathReference* path = nullptr;      ///< the accepted path (odometry frame, core time)
  };
  /// Goal `id` at clock `now`: validated, re-timed and handed to the core, or rejected.
  Submission submit(std::uint64_t id, std::vector<TimedPose> poses,
                    const FollowPathOptions& options, Stamp now);
  /// A goal the adapter could not convert (no frame, no transform): its rejection.
  static GoalResultData reject(std::uint64_t id, GoalCode code, std::string why);
  /// Cancel goal `id`: true when it is the current one (the robot stops at the limits; the
  /// result comes from on_step once the command is zero).
  bool cancel(std::uint64_t id);
  /// A path on the reference topic replaced the reference: the current goal's result.
  std::optional<GoalResultData> on_topic_path();

  struct StepEvents {
    std::optional<GoalFeedbackData> feedback;
    std::optional<GoalResultData> finished;  ///< the current goal ended
  };
  /// After every control step of the core.
  StepEvents on_step(const ControlStep& step);

  GoalPhase phase() const noexcept { return phase_; }
  std::uint64_t current() const noexcept { return id_; }

  /// Options checked: the end rule they ask for; throws std::invalid_argument naming the field.
  static ReferenceEnd end_rule(const FollowPathOptions& o, ReferenceEnd node_default);
  /// The poses re-timed: first at t0 [s], times divided by speed_scale (0 = 1), stretched so no
  /// segment is faster than max_speed (0 = none); *scale gets the overall divisor.
  static std::vector<TimedPose> retime(const std::vector<TimedPose>& poses,
                                       const FollowPathOptions& o, double t0, double* scale);

 private:
  GoalResultData end_goal(GoalCode code, std::string message);

  ControllerCore& core_;
  double feedback_period_;
  GoalPhase phase_ = GoalPhase::idle;
  std::uint64_t id_ = 0;
  double length_ = 0, start_ = 0, duration_ = 0, scale_ = 1;
  Stamp last_feedback_ = 0;
  bool have_feedback_ = false;
};

}  // namespace node
}  // namespace lpv_tracker
