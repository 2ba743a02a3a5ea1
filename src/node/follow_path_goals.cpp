#include "lpv_tracker/node/follow_path_goals.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace lpv_tracker {
namespace node {

namespace {

constexpr double kMaxSpeedScale = 10.0;

/// The largest |velocity limit| of an axis, 0 when it has none.
double velocity_limit(const AxisLimits<double>& a) noexcept {
  return a.has_velocity_limits ? std::max(a.max_velocity, -a.min_velocity) : 0.0;
}

double acceleration_limit(const AxisLimits<double>& a) noexcept {
  return a.has_acceleration_limits ? std::max(a.max_acceleration, -a.min_acceleration) : 0.0;
}

}  // namespace

const char* to_string(GoalCode c) noexcept {
  switch (c) {
    case GoalCode::succeeded:
      return "succeeded";
    case GoalCode::preempted:
      return "preempted";
    case GoalCode::canceled:
      return "canceled";
    case GoalCode::replaced:
      return "replaced";
    case GoalCode::pose_jump:
      return "pose_jump";
    case GoalCode::tracking_error:
      return "tracking_error";
    case GoalCode::invalid_path:
      return "invalid_path";
    case GoalCode::invalid_options:
      return "invalid_options";
  }
  return "unknown";
}

FollowPathGoals::FollowPathGoals(ControllerCore& core, double feedback_period)
    : core_(core), feedback_period_(feedback_period) {
  if (!(std::isfinite(feedback_period) && feedback_period >= 0.0))
    throw std::invalid_argument("FollowPathGoals.feedback_period: must be finite and >= 0 [s]");
}

ReferenceEnd FollowPathGoals::end_rule(const FollowPathOptions& o, ReferenceEnd node_default) {
  if (!(std::isfinite(o.speed_scale) && o.speed_scale >= 0.0 && o.speed_scale <= kMaxSpeedScale))
    throw std::invalid_argument("speed_scale: must be in (0, 10] (0: 1, the path's own times)");
  if (!(std::isfinite(o.max_speed) && o.max_speed >= 0.0))
    throw std::invalid_argument("max_speed: must be finite and >= 0 [m/s] (0: none)");
  if (o.on_reference_end.empty()) return node_default;
  if (o.on_reference_end == "stop") return ReferenceEnd::stop;
  if (o.on_reference_end == "hold") return ReferenceEnd::hold;
  throw std::invalid_argument("on_reference_end: '" + o.on_reference_end +
                              "' is not one of stop|hold (empty: the node's)");
}

std::vector<TimedPose> FollowPathGoals::retime(const std::vector<TimedPose>& poses,
                                               const FollowPathOptions& o, double t0,
                                               double* scale) {
  double k = o.speed_scale > 0.0 ? o.speed_scale : 1.0;
  if (o.max_speed > 0.0) {  // the fastest segment at k, slowed to max_speed
    double fastest = 0.0;
    for (std::size_t i = 1; i < poses.size(); ++i) {
      const double d = std::hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y);
      fastest = std::max(fastest, k * d / (poses[i].t - poses[i - 1].t));
    }
    if (fastest > o.max_speed) k *= o.max_speed / fastest;
  }
  std::vector<TimedPose> out = poses;
  for (TimedPose& p : out) p.t = t0 + (p.t - poses.front().t) / k;
  if (scale) *scale = k;
  return out;
}

GoalResultData FollowPathGoals::reject(std::uint64_t id, GoalCode code, std::string why) {
  return {id, code, "rejected: " + std::move(why)};
}

FollowPathGoals::Submission FollowPathGoals::submit(std::uint64_t id,
                                                    std::vector<TimedPose> poses,
                                                    const FollowPathOptions& options,
                                                    Stamp now) {
  Submission out;
  ReferenceEnd end = ReferenceEnd::stop;
  try {
    end = end_rule(options, core_.command_safety().on_reference_end);
  } catch (const std::invalid_argument& e) {
    out.rejection = reject(id, GoalCode::invalid_options, e.what());
    return out;
  }
  if (poses.empty()) {
    out.rejection = reject(id, GoalCode::invalid_path, "path: empty (no poses)");
    return out;
  }
  ControllerCore::PathOffer offer;
  offer.end = end;
  offer.start_time = core_.path_start_time(now);
  double scale = 1.0;
  try {
    if (path_stamps(poses) == PathStamps::timed) {  // re-timed here; else by the core
      const PathReference check(poses);  // >= 2 poses, finite, increasing stamps (named)
      poses = retime(check.poses(), options, offer.start_time, &scale);
    } else {  // untimed: the options bound the core's time-parameterisation
      offer.speed_scale = options.speed_scale > 0.0 ? std::min(1.0, options.speed_scale) : 1.0;
      offer.max_speed = options.max_speed;
      scale = offer.speed_scale;
    }
  } catch (const std::invalid_argument& e) {  // mixed stamps, or a bad timed path (named)
    out.rejection = reject(id, GoalCode::invalid_path, e.what());
    return out;
  }
  const PathReference* path = core_.offer_path(std::move(poses), now, offer);
  if (!path) {  // an untimed path that cannot be time-parameterised (the core's message)
    out.rejection = reject(id, GoalCode::invalid_path, core_.path_error());
    return out;
  }
  if (phase_ != GoalPhase::idle)
    out.preempted = end_goal(GoalCode::preempted, "preempted by a new goal");
  out.accepted = true;
  out.path = path;
  phase_ = GoalPhase::active;
  id_ = id;
  length_ = path->length();
  start_ = path->start_time();
  duration_ = path->end_time() - path->start_time();
  scale_ = scale;
  have_feedback_ = false;
  return out;
}

bool FollowPathGoals::cancel(std::uint64_t id) {
  if (phase_ == GoalPhase::idle || id != id_) return false;
  if (phase_ == GoalPhase::active) core_.halt();
  phase_ = GoalPhase::canceling;
  return true;
}

std::optional<GoalResultData> FollowPathGoals::on_topic_path() {
  if (phase_ == GoalPhase::idle) return std::nullopt;
  return end_goal(GoalCode::replaced, "aborted: a path on the reference topic took over");
}

GoalResultData FollowPathGoals::end_goal(GoalCode code, std::string message) {
  GoalResultData r{id_, code, std::move(message)};
  phase_ = GoalPhase::idle;
  return r;
}

FollowPathGoals::StepEvents FollowPathGoals::on_step(const ControlStep& step) {
  StepEvents out;
  if (phase_ == GoalPhase::idle) return out;
  const TrackingStatusData& st = step.status;
  const double since = to_seconds(st.stamp - last_feedback_);
  if (!have_feedback_ || since >= feedback_period_ || since < 0.0) {
    GoalFeedbackData f;
    f.id = id_;
    f.stamp = st.stamp;
    f.s = step.reference_s;
    f.length = length_;
    f.fraction = length_ > 0.0 ? std::clamp(f.s / length_, 0.0, 1.0)
                               : (st.reference_finished ? 1.0 : 0.0);
    f.time = std::max(0.0, st.reference_time);
    f.duration = duration_;
    f.e1 = st.e1, f.e2 = st.e2, f.e3 = st.e3;
    f.v = step.cmd.v, f.omega = step.cmd.omega;
    f.time_scale = scale_;
    const CommandLimits<double>& l = core_.command_safety().limits;
    f.max_velocity = velocity_limit(l.linear);
    f.max_angular_velocity = velocity_limit(l.angular);
    f.max_acceleration = acceleration_limit(l.linear);
    f.max_angular_acceleration = acceleration_limit(l.angular);
    f.command_limited = st.command_limited;
    f.canceling = phase_ == GoalPhase::canceling;
    out.feedback = f;
    last_feedback_ = st.stamp;
    have_feedback_ = true;
  }
  const bool stopped = step.cmd.v == 0.0 && step.cmd.omega == 0.0;
  if (phase_ == GoalPhase::canceling) {
    if (stopped) out.finished = end_goal(GoalCode::canceled, "canceled: stopped");
    return out;
  }
  if (st.pose_jump) {
    core_.halt();
    out.finished = end_goal(GoalCode::pose_jump,
                            "aborted: pose jump (odometry moved farther than the velocity "
                            "limits allow, odom_jump_factor): stopping");
  } else if (st.tracking_error_exceeded) {
    core_.halt();
    out.finished = end_goal(GoalCode::tracking_error,
                            "aborted: unreachable path (tracking error beyond "
                            "max_tracking_error / max_heading_error): stopping");
  } else if (st.reference_finished && (stopped || core_.reference_end() == ReferenceEnd::hold)) {
    char off[96];  // how far from the end pose: the client judges whether that is close enough
    std::snprintf(off, sizeof off, " %.3f m from its end pose (e1 %.3f, e2 %.3f m, e3 %.3f rad)",
                  std::hypot(st.e1, st.e2), st.e1, st.e2, st.e3);
    out.finished = end_goal(GoalCode::succeeded,
                            std::string("succeeded: reached the path's end, ") +
                                (stopped && core_.reference_end() == ReferenceEnd::stop
                                     ? "stopped"
                                     : "holding it") +
                                off);
  }
  return out;
}

}  // namespace node
}  // namespace lpv_tracker
