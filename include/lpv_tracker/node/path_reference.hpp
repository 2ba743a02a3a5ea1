// A timed reference from a planner's path (nav_msgs/Path with a stamp on every pose), as the
// core's ReferenceSample: position linear in time between consecutive stamps, heading turning
// at a constant rate between them, feedforward speed v_r0 = displacement along the heading / dt
// and omega_r = heading change / dt of the segment. Before the first stamp the start pose is
// held (v_r0 = 0); from the last stamp on the end pose (finished). Plain C++ (no ROS).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace node {

struct TimedPose {
  double t = 0;    ///< [s]
  double x = 0;    ///< [m]
  double y = 0;    ///< [m]
  double psi = 0;  ///< heading [rad]
};

class PathReference {
 public:
  /// Throws std::invalid_argument naming the first bad pose: fewer than two poses, a
  /// non-finite value, or stamps that do not increase.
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

  /// The reference at time t [s] (same clock as the stamps). noexcept, allocation-free.
  ReferenceSample<double> evaluate(double t) const noexcept {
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

  double start_time() const noexcept { return poses_.front().t; }
  double end_time() const noexcept { return poses_.back().t; }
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
  std::vector<double> s_;  ///< arc length at each pose [m]
};

}  // namespace node
}  // namespace lpv_tracker
