// The last stage of the controller core's step, between the controller's command and cmd_vel
// (docs/ros.md "Command limits, plausibility gate, end of the reference"):
//   1. plausibility gate: a pose jump (odometry moving more between two samples than the
//      velocity limits allow, times odom_jump_factor, plus odom_jump_distance / _angle), or an
//      unreachable reference (|(e1, e2)| > max_tracking_error [m] or |e3| > max_heading_error
//      [rad], eq. (6)), makes the target a stop instead of chasing it. Rules: a pose jump
//      latches until a new reference is set (restart_reference(): a new path; for the scenario's
//      reference, restart the node); a tracking error stops the robot while it is out of range
//      and tracking resumes when it is back (e.g. a new path near the robot);
//   2. end of the reference, on_reference_end: hold keeps controlling towards the end pose (as
//      lpv_sim does); stop makes the target zero, and once end_stop_duration [s] has passed and
//      the command is zero, cmd_vel goes quiet (nothing published) when quiet_after_end (the
//      core sets it unless in lockstep, where the plant needs an answer per step);
//   3. command limits (command_limiter.hpp) on every command, stops included: the robot brakes
//      at the acceleration limits.
// A requested stop (halt(): a FollowPath goal canceled or aborted) makes the target zero like
// the end of the reference with `stop`, until the next reference.
// noexcept and allocation-free.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "lpv_tracker/command_limiter.hpp"
#include "lpv_tracker/control_status.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace node {

enum class ReferenceEnd { stop, hold };
enum class GateFault { none, pose_jump, tracking_error };

const char* to_string(ReferenceEnd e) noexcept;
const char* to_string(GateFault f) noexcept;

struct CommandSafetyConfig {
  CommandLimits<double> limits{};  ///< all off by default (diff_drive_controller's defaults)
  double max_tracking_error = 0.0;  ///< [m] on |(e1, e2)|; 0 = off
  double max_heading_error = 0.0;   ///< [rad] on |e3|; 0 = off
  /// Pose jump: moved more than odom_jump_factor * max|velocity limit| * dt + odom_jump_distance
  /// [m] (and likewise for the heading with odom_jump_angle [rad]) between two odometry
  /// samples dt apart; only on an axis with velocity limits. 0: no pose-jump gate.
  double odom_jump_factor = 2.0;
  double odom_jump_distance = 0.1;  ///< [m]
  double odom_jump_angle = 0.2;     ///< [rad]
  ReferenceEnd on_reference_end = ReferenceEnd::stop;
  double end_stop_duration = 0.5;  ///< [s] of zero cmd_vel after the end, then quiet
  bool quiet_after_end = true;     ///< false: keep publishing the stop (lockstep)

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// What one step of the stage did.
struct SafetyStep {
  Command<double> cmd{};  ///< to publish [m/s, rad/s]
  ControlFlags limits{};  ///< velocity/acceleration/jerk_limited
  GateFault fault = GateFault::none;
  bool at_end = false;  ///< the reference ended and on_reference_end is stop: stopping / quiet
  bool halted = false;  ///< a requested stop (halt()): stopping / quiet
  bool publish = true;  ///< false: quiet after the end (no cmd_vel)
};

class CommandSafety {
 public:
  /// limiter: of config.limits, built by the wiring layer (sim::make_command_limiter) as
  /// sim::ClosedLoop's is.
  CommandSafety(const CommandSafetyConfig& config, CommandLimiter<double> limiter);

  const CommandSafetyConfig& config() const noexcept { return cfg_; }
  /// New command limits from the next step on (runtime tuning); the limiter's last command,
  /// the gate's and the end's state are kept. Validates first (std::invalid_argument, nothing
  /// changed).
  void set_limits(const CommandLimits<double>& limits);
  bool jump_latched() const noexcept { return jump_latched_; }
  /// Distance [m] and heading change [rad] of the jump that latched the gate.
  double jump_distance() const noexcept { return jump_distance_; }

  /// A finite odometry pose at t [s]: checks the move from the previous one (a jump latches).
  void on_pose(const Pose2<double>& pose, double t) noexcept;
  /// A new reference (path): clears a latched pose jump, the end-of-reference state and a
  /// requested stop; its end is handled as config().on_reference_end says.
  void restart_reference() noexcept;
  /// The same, the end of this reference handled as `end` (a FollowPath goal's option).
  void restart_reference(ReferenceEnd end) noexcept;
  /// Stop (target zero, through the limits; quiet once stopped, as at the end with `stop`)
  /// until the next restart_reference().
  void halt() noexcept { halted_ = true; }
  bool halted() const noexcept { return halted_; }
  /// How the end of the current reference is handled.
  ReferenceEnd reference_end() const noexcept { return end_mode_; }

  /// One step of dt [s]: `desired` is the controller's command (zero when it did not run),
  /// `error` eq. (6) (checked when error_known), reference_finished from the reference, t [s]
  /// the step's time.
  SafetyStep step(const Command<double>& desired, const Vector3<double>& error, bool error_known,
                  bool reference_finished, double t, double dt) noexcept;

 private:
  bool error_out_of_range(const Vector3<double>& e) const noexcept;

  CommandSafetyConfig cfg_;
  CommandLimiter<double> limiter_;
  double v_max_ = 0.0, w_max_ = 0.0;  ///< largest |velocity limit| (0: no limit)
  Pose2<double> last_pose_{};
  double last_pose_t_ = 0.0;
  bool have_pose_ = false, jump_latched_ = false;
  double jump_distance_ = 0.0;
  bool end_started_ = false;
  double end_t0_ = 0.0;
  bool halted_ = false;
  ReferenceEnd end_mode_ = ReferenceEnd::stop;
};

// --- implementation (header-only: the node library has no extra source) ---------------------

inline void CommandSafety::set_limits(const CommandLimits<double>& limits) {
  limiter_.set_limits(limits);  // validates
  cfg_.limits = limits;
  const AxisLimits<double>& l = cfg_.limits.linear;
  const AxisLimits<double>& a = cfg_.limits.angular;
  v_max_ = l.has_velocity_limits ? std::max(l.max_velocity, -l.min_velocity) : 0.0;
  w_max_ = a.has_velocity_limits ? std::max(a.max_velocity, -a.min_velocity) : 0.0;
}

inline const char* to_string(ReferenceEnd e) noexcept {
  return e == ReferenceEnd::stop ? "stop" : "hold";
}

inline const char* to_string(GateFault f) noexcept {
  switch (f) {
    case GateFault::none:
      return "none";
    case GateFault::pose_jump:
      return "pose_jump";
    case GateFault::tracking_error:
      return "tracking_error";
  }
  return "unknown";
}

inline void CommandSafetyConfig::validate() const {
  auto need = [](bool ok, const char* field, const char* why) {
    if (!ok) throw std::invalid_argument(std::string("CommandSafetyConfig.") + field + ": " + why);
  };
  limits.validate();
  need(std::isfinite(max_tracking_error) && max_tracking_error >= 0, "max_tracking_error",
       "must be finite and >= 0 [m] (0: off)");
  need(std::isfinite(max_heading_error) && max_heading_error >= 0, "max_heading_error",
       "must be finite and >= 0 [rad] (0: off)");
  need(std::isfinite(odom_jump_factor) && (odom_jump_factor >= 1 || odom_jump_factor == 0),
       "odom_jump_factor", "must be finite and >= 1 (0: no pose-jump gate)");
  need(std::isfinite(odom_jump_distance) && odom_jump_distance >= 0, "odom_jump_distance",
       "must be finite and >= 0 [m]");
  need(std::isfinite(odom_jump_angle) && odom_jump_angle >= 0, "odom_jump_angle",
       "must be finite and >= 0 [rad]");
  need(std::isfinite(end_stop_duration) && end_stop_duration >= 0, "end_stop_duration",
       "must be finite and >= 0 [s]");
}

inline CommandSafety::CommandSafety(const CommandSafetyConfig& config,
                                    CommandLimiter<double> limiter)
    : cfg_((config.validate(), config)),
      limiter_(std::move(limiter)),
      end_mode_(cfg_.on_reference_end) {
  const AxisLimits<double>& l = cfg_.limits.linear;
  const AxisLimits<double>& a = cfg_.limits.angular;
  if (l.has_velocity_limits) v_max_ = std::max(l.max_velocity, -l.min_velocity);
  if (a.has_velocity_limits) w_max_ = std::max(a.max_velocity, -a.min_velocity);
}

inline void CommandSafety::on_pose(const Pose2<double>& pose, double t) noexcept {
  const double dt = t - last_pose_t_;
  if (have_pose_ && dt > 0.0 && !jump_latched_ && cfg_.odom_jump_factor > 0.0) {
    const double moved = std::hypot(pose.x - last_pose_.x, pose.y - last_pose_.y);
    const double turned = std::abs(std::remainder(pose.psi - last_pose_.psi, 6.283185307179586));
    const bool jump_xy =
        v_max_ > 0.0 && moved > cfg_.odom_jump_factor * v_max_ * dt + cfg_.odom_jump_distance;
    const bool jump_psi =
        w_max_ > 0.0 && turned > cfg_.odom_jump_factor * w_max_ * dt + cfg_.odom_jump_angle;
    if (jump_xy || jump_psi) {
      jump_latched_ = true;
      jump_distance_ = moved;
    }
  }
  // dt <= 0 (a duplicate, time going back): the pose is the new reference point, unchecked
  last_pose_ = pose;
  last_pose_t_ = t;
  have_pose_ = true;
}

inline void CommandSafety::restart_reference() noexcept {
  restart_reference(cfg_.on_reference_end);
}

inline void CommandSafety::restart_reference(ReferenceEnd end) noexcept {
  jump_latched_ = false;
  end_started_ = false;
  halted_ = false;
  end_mode_ = end;
}

inline bool CommandSafety::error_out_of_range(const Vector3<double>& e) const noexcept {
  return (cfg_.max_tracking_error > 0.0 && std::hypot(e(0), e(1)) > cfg_.max_tracking_error) ||
         (cfg_.max_heading_error > 0.0 && std::abs(e(2)) > cfg_.max_heading_error);
}

inline SafetyStep CommandSafety::step(const Command<double>& desired, const Vector3<double>& error,
                                      bool error_known, bool reference_finished, double t,
                                      double dt) noexcept {
  SafetyStep out;
  out.at_end = reference_finished && end_mode_ == ReferenceEnd::stop;
  out.halted = halted_;
  if (jump_latched_)
    out.fault = GateFault::pose_jump;
  else if (error_known && !out.at_end && !halted_ && error_out_of_range(error))
    out.fault = GateFault::tracking_error;
  const bool stop = out.fault != GateFault::none || out.at_end || halted_;
  const LimitedCommand<double> lim = limiter_.limit(stop ? Command<double>{} : desired, dt);
  out.cmd = lim.command;
  out.limits = lim.flags;
  if (!out.at_end && !halted_) {
    end_started_ = false;
    return out;
  }
  if (!end_started_) {
    end_started_ = true;
    end_t0_ = t;
  }
  out.publish = !(cfg_.quiet_after_end && t - end_t0_ >= cfg_.end_stop_duration &&
                  out.cmd.v == 0.0 && out.cmd.omega == 0.0);
  return out;
}

}  // namespace node
}  // namespace lpv_tracker
