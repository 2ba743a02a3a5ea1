// Untimed waypoints (a planner's path: x, y [m], no usable stamps or headings) as a chain of
// straight lines and circular fillet arcs (Segment, reference_trajectory.hpp) whose curvature
// stays within a bound (docs/design.md section 3.9):
//   1. a pose closer than duplicate_tolerance to the last one kept is dropped; a pose where the
//      path goes straight on (turn below collinear_tolerance) is merged into its line; with
//      simplify_tolerance > 0 the poses are thinned by Douglas-Peucker (a pose is kept only if
//      the polyline of the kept ones would pass farther than simplify_tolerance from it), which
//      turns a grid planner's staircase into its diagonal;
//   2. every remaining interior pose i is a corner of turn phi_i (the change of the legs'
//      heading, in (-pi, pi)) replaced by an arc of radius R = 1 / max_curvature tangent to both
//      legs: it starts and ends d_i = R tan(|phi_i| / 2) from the corner;
//   3. when a leg is too short for the tangent lengths at its two ends (d_a + d_b > L), both are
//      shrunk in proportion (d_a L / (d_a + d_b)) and that corner's radius becomes
//      d_i / tan(|phi_i| / 2) < R: the corner is "tightened" (counted; its curvature is above the
//      bound, and path_timing.hpp's speed limit keeps |omega| <= omega_max on it).
// Headings come from the geometry (the legs' directions), never from the poses' orientations.
// A turn of 180 deg (the path reverses) cannot be filleted and is rejected. Builds vectors
// (allocates): once per path, not in the control loop.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lpv_tracker/angles.hpp"
#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

/// One untimed pose of a planner's path [m].
template <typename Scalar = double>
struct Waypoint {
  Scalar x = Scalar(0);
  Scalar y = Scalar(0);
};

template <typename Scalar = double>
struct PathSmoothingConfig {
  Scalar max_curvature = Scalar(2);           ///< fillet curvature 1/R [1/m], > 0
  Scalar duplicate_tolerance = Scalar(1e-3);  ///< closer poses are one [m], >= 0
  Scalar collinear_tolerance = Scalar(1e-6);  ///< smaller turns are straight on [rad], >= 0
  /// Turns larger than pi minus this are reversals, rejected [rad], in (0, pi/2).
  Scalar reversal_tolerance = Scalar(0.0175);
  /// Douglas-Peucker tolerance [m], >= 0 (0: off): poses within it of the thinned polyline go.
  Scalar simplify_tolerance = Scalar(0);

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    auto need = [](bool ok, const std::string& field, const char* why) {
      if (!ok) throw std::invalid_argument("PathSmoothingConfig." + field + ": " + why);
    };
    need(is_finite(max_curvature) && max_curvature > Scalar(0), "max_curvature",
         "must be finite and > 0 [1/m]");
    need(is_finite(duplicate_tolerance) && !(duplicate_tolerance < Scalar(0)),
         "duplicate_tolerance", "must be finite and >= 0 [m]");
    need(is_finite(collinear_tolerance) && !(collinear_tolerance < Scalar(0)),
         "collinear_tolerance", "must be finite and >= 0 [rad]");
    need(is_finite(reversal_tolerance) && reversal_tolerance > Scalar(0) &&
             reversal_tolerance < pi<Scalar>() / Scalar(2),
         "reversal_tolerance", "must be in (0, pi/2) [rad]");
    need(is_finite(simplify_tolerance) && !(simplify_tolerance < Scalar(0)),
         "simplify_tolerance", "must be finite and >= 0 [m] (0: off)");
  }
};

/// The smoothed geometry: start pose and segments (their v_r0 unset: the speed is
/// path_timing.hpp's), ready for ReferenceTrajectoryConfig.
template <typename Scalar = double>
struct SmoothedPath {
  Pose2<Scalar> start{};  ///< the first pose, heading along the first leg
  std::vector<Segment<Scalar>> segments;
  std::vector<std::size_t> corner_pose;  ///< per arc segment (else npos): the input pose index
  std::size_t corners = 0;               ///< fillet arcs
  std::size_t corners_tightened = 0;     ///< arcs tighter than 1 / max_curvature (step 3)
  Scalar max_curvature = Scalar(0);      ///< largest |curvature| of the segments [1/m]
};

/// Steps 1-3 of the header comment. Throws std::invalid_argument "path: poses[i].x: ..." for a
/// non-finite coordinate, "path: ..." for fewer than two poses, a path without length, or a
/// reversal (naming its pose).
template <typename Scalar = double>
SmoothedPath<Scalar> smooth_path(const std::vector<Waypoint<Scalar>>& poses,
                                 const PathSmoothingConfig<Scalar>& config) {
  using std::abs;
  using std::atan2;
  using std::hypot;
  using std::tan;
  config.validate();
  const auto fail = [](const std::string& why) { throw std::invalid_argument("path: " + why); };
  const auto at = [](std::size_t i) { return "poses[" + std::to_string(i) + "]"; };
  if (poses.size() < 2) fail("needs at least two poses (got " + std::to_string(poses.size()) + ")");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!is_finite(poses[i].x)) fail(at(i) + ".x: must be finite [m]");
    if (!is_finite(poses[i].y)) fail(at(i) + ".y: must be finite [m]");
  }
  // Step 1: kept poses (with their input index); a straight-on pose is replaced by the next.
  std::vector<Waypoint<Scalar>> p;
  std::vector<std::size_t> index;
  const auto heading = [](const Waypoint<Scalar>& a, const Waypoint<Scalar>& b) {
    return atan2(b.y - a.y, b.x - a.x);
  };
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Waypoint<Scalar>& q = poses[i];
    if (!p.empty() && !(hypot(q.x - p.back().x, q.y - p.back().y) > config.duplicate_tolerance))
      continue;
    if (p.size() >= 2) {
      const std::size_t n = p.size();
      const Scalar turn = wrap_angle(heading(p[n - 1], q) - heading(p[n - 2], p[n - 1]));
      if (!(abs(turn) > config.collinear_tolerance)) {
        p.back() = q;
        index.back() = i;
        continue;
      }
    }
    p.push_back(q);
    index.push_back(i);
  }
  if (p.size() < 2)
    fail("all poses within duplicate_tolerance of " + at(0) + ": the path has no length");
  if (config.simplify_tolerance > Scalar(0) && p.size() > 2) {  // Douglas-Peucker
    std::vector<char> keep(p.size(), 0);
    keep.front() = keep.back() = 1;
    std::vector<std::pair<std::size_t, std::size_t>> todo{{0, p.size() - 1}};
    while (!todo.empty()) {
      const auto [a, b] = todo.back();
      todo.pop_back();
      const Scalar ex = p[b].x - p[a].x, ey = p[b].y - p[a].y, len2 = ex * ex + ey * ey;
      Scalar worst = Scalar(0);
      std::size_t far = a;
      for (std::size_t i = a + 1; i < b; ++i) {  // distance to the segment a-b
        const Scalar qx = p[i].x - p[a].x, qy = p[i].y - p[a].y;
        const Scalar u = len2 > Scalar(0)
                             ? std::max(Scalar(0), std::min(Scalar(1), (qx * ex + qy * ey) / len2))
                             : Scalar(0);
        const Scalar dist = hypot(qx - u * ex, qy - u * ey);
        if (dist > worst) worst = dist, far = i;
      }
      if (worst > config.simplify_tolerance) {
        keep[far] = 1;
        todo.push_back({a, far});
        todo.push_back({far, b});
      }
    }
    std::size_t n = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (keep[i]) p[n] = p[i], index[n] = index[i], ++n;
    p.resize(n);
    index.resize(n);
  }

  // Step 2: legs and corners.
  const std::size_t m = p.size();
  std::vector<Scalar> leg(m - 1), dir(m - 1);
  for (std::size_t j = 0; j + 1 < m; ++j) {
    leg[j] = hypot(p[j + 1].x - p[j].x, p[j + 1].y - p[j].y);
    dir[j] = heading(p[j], p[j + 1]);
  }
  const Scalar R = Scalar(1) / config.max_curvature;
  std::vector<Scalar> turn(m, Scalar(0)), d(m, Scalar(0));  // per pose; 0 at both ends
  for (std::size_t i = 1; i + 1 < m; ++i) {
    turn[i] = wrap_angle(dir[i] - dir[i - 1]);
    if (abs(turn[i]) > pi<Scalar>() - config.reversal_tolerance)
      fail(at(index[i]) + ": the path reverses here (a turn of " +
           std::to_string(static_cast<double>(rad_to_deg(abs(turn[i])))) +
           " deg); split it into paths that go forwards");
    d[i] = R * tan(abs(turn[i]) / Scalar(2));
  }
  // Step 3: shrink tangent lengths that do not fit their legs, in proportion.
  std::vector<Scalar> fit = d;
  for (std::size_t j = 0; j + 1 < m; ++j) {
    const Scalar need = d[j] + d[j + 1];
    if (need > leg[j]) {
      const Scalar k = leg[j] / need;
      fit[j] = std::min(fit[j], d[j] * k);
      fit[j + 1] = std::min(fit[j + 1], d[j + 1] * k);
    }
  }

  SmoothedPath<Scalar> out;
  out.start = Pose2<Scalar>{p[0].x, p[0].y, dir[0]};
  const auto npos = static_cast<std::size_t>(-1);
  const Scalar v_unset = Scalar(1);  // a placeholder > 0 (ReferenceTrajectoryConfig.validate)
  for (std::size_t j = 0; j + 1 < m; ++j) {
    const Scalar straight = leg[j] - fit[j] - fit[j + 1];
    if (straight > Scalar(1e-9) * (Scalar(1) + leg[j])) {
      out.segments.push_back(Segment<Scalar>::line(straight, v_unset));
      out.corner_pose.push_back(npos);
    }
    const std::size_t c = j + 1;
    if (c + 1 < m) {
      const Scalar radius = fit[c] < d[c] ? fit[c] / tan(abs(turn[c]) / Scalar(2)) : R;
      if (fit[c] < d[c]) ++out.corners_tightened;
      out.segments.push_back(Segment<Scalar>::arc(radius, turn[c], v_unset));
      out.corner_pose.push_back(index[c]);
      ++out.corners;
      out.max_curvature = std::max(out.max_curvature, Scalar(1) / radius);
    }
  }
  return out;
}

}  // namespace lpv_tracker
