// A reference from a planner's path (nav_msgs/Path) as the core's ReferenceSample. Plain C++
// (no ROS). make_path_reference() is the entry point of every path input (the topic, an action
// goal): it reads the stamps and builds one of
//   - timed (the stamps increase strictly): position linear in time between consecutive stamps,
//     heading turning at a constant rate between them, feedforward speed v_r0 = displacement
//     along the heading / dt and omega_r = heading change / dt of the segment. Before the first
//     stamp the start pose is held (v_r0 = 0); from the last stamp on the end pose (finished);
//   - untimed (every stamp the same, as navfn / global_planner stamp them, or none set: the
//     adapter passes a zero stamp as NaN): the poses' positions time-parameterised by
//     TimedPath (path_timing.hpp: fillet corners, a speed profile within the timing limits,
//     from rest to rest), starting at start_time; the poses' orientations are not used.
// Anything else (some stamps increasing, others equal or going back, some set and others not) is
// rejected naming the first pose that breaks the rule.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/path_timing.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace node {

struct TimedPose {
  double t = 0;    ///< [s]; NaN = no stamp (header.stamp 0)
  double x = 0;    ///< [m]
  double y = 0;    ///< [m]
  double psi = 0;  ///< heading [rad]
};

/// How a path's stamps are read (see the header comment).
enum class PathStamps { timed, untimed };

/// timed when every stamp is finite and they increase strictly; untimed when none is finite
/// or all are equal. Otherwise throws std::invalid_argument "path: poses[i]: ..." naming the
/// first pose that breaks both rules. Fewer than two poses: timed (the constructors reject it).
inline PathStamps path_stamps(const std::vector<TimedPose>& poses) {
  if (poses.size() < 2) return PathStamps::timed;
  const bool set0 = std::isfinite(poses[0].t);
  bool all_equal = true, increasing = true;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const std::string at = "path: poses[" + std::to_string(i) + "]: ";
    if (std::isfinite(poses[i].t) != set0)
      throw std::invalid_argument(
          at + (set0 ? "stamp unset (0) while poses[0]'s is set"
                     : "stamp set while poses[0]'s is unset (0)") +
          ": stamp every pose, increasing (a timed path), or none / all alike (untimed)");
    if (!set0) continue;
    all_equal = all_equal && poses[i].t == poses[0].t;
    increasing = increasing && poses[i].t > poses[i - 1].t;
    if (!all_equal && !increasing)
      throw std::invalid_argument(
          at + "stamp does not increase (timed: increasing throughout; untimed: all equal "
               "or unset)");
  }
  return set0 && !all_equal ? PathStamps::timed : PathStamps::untimed;
}

class PathReference {
 public:
  /// A timed path. Throws std::invalid_argument naming the first bad pose: fewer than two
  /// poses, a non-finite value, or stamps that do not increase.
  explicit PathReference(std::vector<TimedPose> poses) : poses_(std::move(poses)) {
    if (poses_.size() < 2) throw std::invalid_argument("path: needs at least two poses");
    s_.assign(poses_.size(), 0.0);
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      const TimedPose& p = poses_[i];
      const std::string at = "path: poses[" + std::to_string(i) + "]: ";
      if (!std::isfinite(p.t) || !std::isfinite(p.x) || !std::isfinite(p.y) ||
          !std::isfinite(p.psi))
        throw std::invalid_argument(at + "non-finite stamp or pose");
      if (i > 0) {
        if (!(p.t > poses_[i - 1].t)) throw std::invalid_argument(at + "stamp does not increase");
        s_[i] = s_[i - 1] + std::hypot(p.x - poses_[i - 1].x, p.y - poses_[i - 1].y);
      }
    }
  }

  /// An untimed path: the poses' positions time-parameterised by TimedPath within `timing`,
  /// starting at start_time [s]. Throws std::invalid_argument "path: ..." (TimedPath's: the
  /// pose and field) or "PathTimingConfig.<field>: ...".
  PathReference(std::vector<TimedPose> poses, const PathTimingConfig<double>& timing,
                double start_time)
      : poses_(std::move(poses)), start_(start_time) {
    if (!std::isfinite(start_time))
      throw std::invalid_argument("path: start_time must be finite [s]");
    std::vector<Waypoint<double>> waypoints;
    waypoints.reserve(poses_.size());
    for (const TimedPose& p : poses_) waypoints.push_back({p.x, p.y});
    timing_.emplace(waypoints, timing);
  }

  /// The reference at time t [s] (same clock as the stamps). noexcept, allocation-free.
  ReferenceSample<double> evaluate(double t) const noexcept {
    if (timing_) return timing_->evaluate(t - start_);
    ReferenceSample<double> r;
    if (!(t > poses_.front().t)) return at_pose(0, false);  // also for a non-finite t
    if (t >= poses_.back().t) return at_pose(poses_.size() - 1, true);
    const auto it = std::upper_bound(poses_.begin(), poses_.end(), t,
                                     [](double tt, const TimedPose& p) { return tt < p.t; });
    const std::size_t k = std::size_t(it - poses_.begin()) - 1;
    const TimedPose& a = poses_[k];
    const TimedPose& b = poses_[k + 1];
    const double dt = b.t - a.t;
    const double u = (t - a.t) / dt;
    const double dpsi = wrap_angle(b.psi - a.psi);
    r.x = a.x + u * (b.x - a.x);
    r.y = a.y + u * (b.y - a.y);
    r.psi = wrap_angle(a.psi + u * dpsi);
    const double mid = a.psi + 0.5 * dpsi;  // signed speed along the segment's mean heading
    r.v_r0 = ((b.x - a.x) * std::cos(mid) + (b.y - a.y) * std::sin(mid)) / dt;
    r.omega_r = dpsi / dt;
    r.curvature = std::abs(r.v_r0) > 1e-9 ? r.omega_r / r.v_r0 : 0.0;
    r.s = s_[k] + u * (s_[k + 1] - s_[k]);
    r.segment = k;
    r.finished = false;
    return r;
  }

  /// [s] on the stamps' clock: the first stamp, or (untimed) the start_time given.
  double start_time() const noexcept { return timing_ ? start_ : poses_.front().t; }
  double end_time() const noexcept {
    return timing_ ? start_ + timing_->duration() : poses_.back().t;
  }
  bool timed() const noexcept { return !timing_; }
  /// Untimed: moves the start to t [s] (finite; ControllerCore anchors it at the first control
  /// step with fresh odometry). A timed path keeps its stamps.
  void start_at(double t) noexcept {
    if (timing_ && std::isfinite(t)) start_ = t;
  }
  /// The time-parameterisation of an untimed path (nullptr for a timed one).
  const TimedPath<double>* timing() const noexcept { return timing_ ? &*timing_ : nullptr; }
  /// Arc length [m]: of the polyline through the poses (timed), of the smoothed path (untimed).
  double length() const noexcept { return timing_ ? timing_->length() : s_.back(); }
  /// The poses as given (an untimed path's stamps and orientations are not used).
  const std::vector<TimedPose>& poses() const noexcept { return poses_; }

 private:
  ReferenceSample<double> at_pose(std::size_t i, bool finished) const noexcept {
    ReferenceSample<double> r;
    r.x = poses_[i].x;
    r.y = poses_[i].y;
    r.psi = wrap_angle(poses_[i].psi);
    r.s = s_[i];
    r.segment = i;
    r.finished = finished;
    return r;
  }

  std::vector<TimedPose> poses_;
  std::vector<double> s_;  ///< arc length at each pose [m] (timed)
  std::optional<TimedPath<double>> timing_;  ///< untimed: the time-parameterisation
  double start_ = 0.0;  ///< untimed: the start time [s]
};

/// The entry point of every path input: a timed or an untimed path (path_stamps()) as a
/// reference; an untimed one is time-parameterised within `timing` from start_time [s] (e.g.
/// the clock when it arrives). Throws std::invalid_argument "path: ..." naming the pose (and
/// field) at fault, or "PathTimingConfig.<field>: ..." for bad limits.
inline PathReference make_path_reference(std::vector<TimedPose> poses,
                                         const PathTimingConfig<double>& timing,
                                         double start_time) {
  if (path_stamps(poses) == PathStamps::timed) return PathReference(std::move(poses));
  return PathReference(std::move(poses), timing, start_time);
}

}  // namespace node
}  // namespace lpv_tracker
