// Time-parameterisation of untimed paths (path_smoothing.hpp, path_timing.hpp): known-answer
// profiles (trapezoid, triangle, a right-angle fillet), the limits at every sample of a fine
// grid, and the degenerate inputs rejected naming the pose and field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/path_timing.hpp"

namespace lt = lpv_tracker;
using W = lt::Waypoint<double>;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-9;

lt::PathTimingConfig<double> limits(double v, double a, double w, double kappa) {
  lt::PathTimingConfig<double> c;
  c.max_velocity = v;
  c.max_acceleration = a;
  c.max_angular_velocity = w;
  c.smoothing.max_curvature = kappa;
  return c;
}

/// The message of the std::invalid_argument that f throws ("" if none).
template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// Every limit at every sample of a grid of dt over the whole path (and past its end).
void expect_within_limits(const lt::TimedPath<double>& path, double dt) {
  const auto& c = path.config();
  const double v_max = c.speed_factor * c.max_velocity;
  const double kappa_max = path.smoothed().corners_tightened == 0
                               ? c.smoothing.max_curvature
                               : path.smoothed().max_curvature;
  lt::ReferenceSample<double> prev = path.evaluate(0.0);
  double prev_v = 0.0;
  for (double t = dt; t < path.duration() + 1.0; t += dt) {
    const lt::ReferenceSample<double> r = path.evaluate(t);
    const lt::PathProfileSample<double> p = path.profile(t);
    ASSERT_TRUE(std::isfinite(r.x) && std::isfinite(r.y) && std::isfinite(r.psi)) << t;
    EXPECT_GE(r.v_r0, 0.0) << t;
    EXPECT_LE(r.v_r0, v_max + kTol) << t;
    EXPECT_LE(std::abs(p.a), c.max_acceleration + kTol) << t;
    EXPECT_LE(std::abs(r.omega_r), c.max_angular_velocity + kTol) << t;
    EXPECT_LE(std::abs(r.curvature), kappa_max + kTol) << t;
    EXPECT_NEAR(r.omega_r, r.v_r0 * r.curvature, kTol) << t;
    // the speed is the derivative of the position and changes by at most a_max dt
    EXPECT_LE(std::hypot(r.x - prev.x, r.y - prev.y), v_max * dt + kTol) << t;
    EXPECT_LE(std::abs(r.v_r0 - prev_v), c.max_acceleration * dt + kTol) << t;
    // inside one arc, |d omega / dt| = |a kappa| <= max_angular_acceleration
    if (r.segment == prev.segment && r.curvature != 0.0) {
      EXPECT_LE(std::abs(r.omega_r - prev.omega_r), c.max_angular_acceleration * dt + kTol) << t;
    }
    prev = r;
    prev_v = r.v_r0;
  }
  EXPECT_TRUE(prev.finished);
  EXPECT_EQ(prev.v_r0, 0.0);
}
}  // namespace

TEST(PathTiming, StraightLineIsTheExactTrapezoid) {
  // 2 m at v_max 0.5, a_max 0.25: 2 s up over 0.5 m, 1 m cruising in 2 s, 2 s down.
  const lt::TimedPath<double> path({W{0, 0}, W{2, 0}}, limits(0.5, 0.25, 1.0, 2.0));
  EXPECT_NEAR(path.duration(), 6.0, 1e-12);
  EXPECT_NEAR(path.length(), 2.0, 1e-12);
  EXPECT_EQ(path.profile(0.0).v, 0.0);
  EXPECT_NEAR(path.profile(1.0).v, 0.25, 1e-12);
  EXPECT_NEAR(path.profile(1.0).s, 0.125, 1e-12);
  EXPECT_NEAR(path.profile(1.0).a, 0.25, 1e-12);
  EXPECT_NEAR(path.profile(3.0).v, 0.5, 1e-12);
  EXPECT_NEAR(path.profile(3.0).s, 1.0, 1e-12);
  EXPECT_EQ(path.profile(3.0).a, 0.0);
  EXPECT_NEAR(path.profile(5.0).v, 0.25, 1e-12);
  EXPECT_NEAR(path.profile(5.0).a, -0.25, 1e-12);
  const lt::ReferenceSample<double> end = path.evaluate(6.0);
  EXPECT_TRUE(end.finished);
  EXPECT_NEAR(end.x, 2.0, 1e-12);
  EXPECT_EQ(end.v_r0, 0.0);
  EXPECT_FALSE(path.evaluate(5.999).finished);
  expect_within_limits(path, 1e-3);
}

TEST(PathTiming, ShortLineIsTheExactTriangle) {
  // 0.5 m with a_max 0.25: never reaches 0.5 m/s; peak sqrt(a L) at T/2, T = 2 sqrt(L / a).
  const lt::TimedPath<double> path({W{1, 1}, W{1.5, 1}}, limits(0.5, 0.25, 1.0, 2.0));
  EXPECT_NEAR(path.duration(), 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(path.profile(std::sqrt(2.0)).v, std::sqrt(0.125), 1e-12);
  EXPECT_NEAR(path.profile(std::sqrt(2.0)).s, 0.25, 1e-12);
  expect_within_limits(path, 1e-3);
}

TEST(PathTiming, RightAngleCornerGetsTheFilletRadiusAndTheArcSpeed) {
  // R = 1 / max_curvature = 0.5 m, tangent length R tan(45 deg) = 0.5 m: line 1.5, arc, line
  // 1.5. On the arc v = omega_max R = 0.3 m/s < v_max.
  const lt::TimedPath<double> path({W{0, 0}, W{2, 0}, W{2, 2}}, limits(0.5, 0.25, 0.6, 2.0));
  const auto& segs = path.smoothed().segments;
  ASSERT_EQ(segs.size(), 3u);
  EXPECT_EQ(path.smoothed().corners, 1u);
  EXPECT_EQ(path.smoothed().corners_tightened, 0u);
  EXPECT_EQ(path.smoothed().corner_pose[1], 1u);
  EXPECT_NEAR(segs[0].length, 1.5, 1e-12);
  EXPECT_EQ(segs[1].kind, lt::SegmentKind::arc);
  EXPECT_NEAR(segs[1].radius, 0.5, 1e-12);
  EXPECT_NEAR(segs[1].turn, kPi / 2, 1e-12);
  EXPECT_NEAR(segs[2].length, 1.5, 1e-12);
  EXPECT_NEAR(path.speed_cap(1), 0.3, 1e-12);
  EXPECT_NEAR(path.join_speed(1), 0.3, 1e-12);
  EXPECT_NEAR(path.join_speed(2), 0.3, 1e-12);
  // the arc is driven at 0.3 m/s throughout: its middle at s = 1.5 + R pi / 4
  const double s_mid = 1.5 + 0.5 * kPi / 4;
  double t_mid = 0.0;
  for (double t = 0; t < path.duration(); t += 1e-4)
    if (path.profile(t).s <= s_mid) t_mid = t;
  const lt::ReferenceSample<double> mid = path.evaluate(t_mid);
  EXPECT_NEAR(mid.v_r0, 0.3, 1e-12);
  EXPECT_NEAR(mid.curvature, 2.0, 1e-12);
  EXPECT_NEAR(mid.omega_r, 0.6, 1e-12);
  EXPECT_NEAR(mid.x, 1.5 + 0.5 * std::sin(kPi / 4), 1e-4);  // centre (1.5, 0.5)
  EXPECT_NEAR(mid.y, 0.5 - 0.5 * std::cos(kPi / 4), 1e-4);
  EXPECT_NEAR(mid.psi, kPi / 4, 1e-3);
  // known answer of the whole: line 1.5 m from rest to 0.5 m/s (1 m... see the trapezoid) and
  // down to 0.3 m/s; arc R pi / 2 at 0.3 m/s; the mirror image after it
  const double up = 0.5 / 0.25, down = (0.5 - 0.3) / 0.25;  // [s]
  const double s_up = 0.5 * 0.5 / (2 * 0.25), s_down = (0.25 - 0.09) / (2 * 0.25);  // [m]
  const double line_t = up + down + (1.5 - s_up - s_down) / 0.5;
  EXPECT_NEAR(path.duration(), 2 * line_t + 0.5 * kPi / 2 / 0.3, 1e-9);
  const lt::ReferenceSample<double> end = path.evaluate(path.duration());
  EXPECT_NEAR(end.x, 2.0, 1e-12);
  EXPECT_NEAR(end.y, 2.0, 1e-12);
  EXPECT_NEAR(end.psi, kPi / 2, 1e-12);
  expect_within_limits(path, 1e-3);
}

TEST(PathTiming, LimitsHoldAtEverySampleOfAPlannerLikePath) {
  // left and right corners of 30..135 deg, short legs, a slope factor and a finite angular
  // acceleration bound
  lt::PathTimingConfig<double> c = limits(0.6, 0.4, 0.8, 2.5);
  c.max_angular_acceleration = 0.5;
  c.speed_factor = lt::slope_speed_factor(0.3);
  const std::vector<W> poses{W{0, 0},   W{1, 0},     W{1.5, 0.3}, W{1.5, 1.2}, W{0.8, 1.9},
                             W{1.6, 2.4}, W{3.0, 2.4}, W{3.2, 1.0}};
  const lt::TimedPath<double> path(poses, c);
  EXPECT_EQ(path.smoothed().corners, 6u);
  EXPECT_EQ(path.smoothed().corners_tightened, 0u);
  EXPECT_LE(path.smoothed().max_curvature, 2.5 + 1e-12);
  expect_within_limits(path, 1e-3);
  const lt::ReferenceSample<double> end = path.evaluate(path.duration());
  EXPECT_NEAR(end.x, 3.2, 1e-9);
  EXPECT_NEAR(end.y, 1.0, 1e-9);
  // the cruise speed on the first straight is the slope-capped one
  double v_top = 0.0;
  for (double t = 0; t < path.duration(); t += 1e-3) v_top = std::max(v_top, path.profile(t).v);
  EXPECT_LE(v_top, 0.6 * std::cos(0.3) + 1e-12);
  EXPECT_GT(v_top, 0.9 * 0.6 * std::cos(0.3));
}

TEST(PathTiming, ShortLegsTightenTheCornerAndKeepOmegaWithinItsLimit) {
  // a 0.1 m jog: both 90 deg corners need 0.5 m of leg, get 0.05 m: radius 0.05 m
  const lt::TimedPath<double> path({W{0, 0}, W{1, 0}, W{1, 0.1}, W{2, 0.1}},
                                   limits(0.5, 0.5, 0.6, 2.0));
  EXPECT_EQ(path.smoothed().corners, 2u);
  EXPECT_EQ(path.smoothed().corners_tightened, 2u);
  EXPECT_NEAR(path.smoothed().max_curvature, 20.0, 1e-9);
  EXPECT_NEAR(path.speed_cap(1), 0.6 * 0.05, 1e-12);
  expect_within_limits(path, 1e-3);
}

TEST(PathTiming, HeadingsComeFromTheGeometry) {
  const lt::TimedPath<double> path({W{0, 0}, W{1, 1}}, limits(0.5, 0.5, 1.0, 2.0));
  EXPECT_NEAR(path.evaluate(0.0).psi, kPi / 4, 1e-12);
  EXPECT_NEAR(path.evaluate(1.0).psi, kPi / 4, 1e-12);
  EXPECT_EQ(path.evaluate(0.0).v_r0, 0.0);  // from rest
}

TEST(PathTiming, DuplicateAndCollinearPosesMerge) {
  const lt::TimedPath<double> path({W{0, 0}, W{1, 0}, W{1, 0}, W{1.0004, 0}, W{2, 0}, W{3, 0}},
                                   limits(0.5, 0.5, 1.0, 2.0));
  ASSERT_EQ(path.smoothed().segments.size(), 1u);
  EXPECT_EQ(path.smoothed().corners, 0u);
  EXPECT_NEAR(path.length(), 3.0, 1e-12);
}

TEST(PathTiming, DegenerateInputsAreRejectedNamingThePoseAndField) {
  const auto cfg = limits(0.5, 0.5, 1.0, 2.0);
  const auto make = [&cfg](std::vector<W> p) {
    return error_of([&] { lt::TimedPath<double>(p, cfg); });
  };
  EXPECT_EQ(make({W{0, 0}}), "path: needs at least two poses (got 1)");
  EXPECT_EQ(make({W{0, 0}, W{1, 0}, W{NAN, 0}}), "path: poses[2].x: must be finite [m]");
  EXPECT_EQ(make({W{0, 0}, W{1, INFINITY}}), "path: poses[1].y: must be finite [m]");
  EXPECT_EQ(make({W{1, 1}, W{1, 1.0001}, W{1, 1}}),
            "path: all poses within duplicate_tolerance of poses[0]: the path has no length");
  const std::string reversal = make({W{0, 0}, W{1, 0}, W{2, 0}, W{0.5, 0}});
  EXPECT_EQ(reversal.rfind("path: poses[2]: the path reverses here (a turn of 180", 0), 0u)
      << reversal;

  auto bad = cfg;
  bad.max_velocity = 0.0;
  EXPECT_EQ(error_of([&] { lt::TimedPath<double>({W{0, 0}, W{1, 0}}, bad); }),
            "PathTimingConfig.max_velocity: must be finite and > 0 [m/s]");
  bad = cfg;
  bad.speed_factor = 1.5;
  EXPECT_EQ(error_of([&] { bad.validate(); }), "PathTimingConfig.speed_factor: must be in (0, 1]");
  bad = cfg;
  bad.smoothing.max_curvature = NAN;
  EXPECT_EQ(error_of([&] { bad.validate(); }),
            "PathSmoothingConfig.max_curvature: must be finite and > 0 [1/m]");
}

TEST(PathTiming, LimitsComeFromTheCommandLimiterWithHeadroom) {
  lt::CommandLimits<double> l;
  l.linear.has_velocity_limits = true;
  l.linear.max_velocity = 0.4;
  l.linear.min_velocity = 0.0;  // no reversing: does not bound a path that goes forwards
  l.linear.has_acceleration_limits = true;
  l.linear.max_acceleration = 1.0;
  l.linear.min_acceleration = -0.5;
  l.angular.has_velocity_limits = true;
  l.angular.max_velocity = 2.0;
  l.angular.min_velocity = -1.0;
  const lt::PathTimingConfig<double> base = limits(0.3, 1.0, 1.0, 2.0);
  const lt::PathTimingConfig<double> c = lt::path_timing_within(l, base, 0.8);
  EXPECT_NEAR(c.max_velocity, 0.3, 1e-12);           // base is tighter than 0.8 * 0.4
  EXPECT_NEAR(c.max_acceleration, 0.8 * 0.5, 1e-12);  // braking is the smaller
  EXPECT_NEAR(c.max_angular_velocity, 0.8 * 1.0, 1e-12);
  EXPECT_EQ(c.max_angular_acceleration, std::numeric_limits<double>::infinity());  // off
  EXPECT_THROW(lt::path_timing_within(l, base, 0.0), std::invalid_argument);
  EXPECT_NEAR(lt::slope_speed_factor(kPi / 6), std::sqrt(3.0) / 2, 1e-15);
  EXPECT_EQ(lt::slope_speed_factor(NAN), 1.0);
}

TEST(PathTiming, SimplificationTurnsAGridStaircaseIntoItsDiagonal) {
  // a grid planner's diagonal: 5 cm steps in x then y. Filleted as it is, every step is a
  // tightened corner and the crawl takes 12 times as long as the diagonal (125 s vs 10.4 s).
  std::vector<W> stair;
  for (int k = 0; k < 40; ++k) {
    stair.push_back(W{0.05 * k, 0.05 * k});
    stair.push_back(W{0.05 * (k + 1), 0.05 * k});
  }
  stair.push_back(W{2.0, 2.0});
  lt::PathTimingConfig<double> c = limits(0.3, 0.3, 1.0, 2.0);
  const lt::TimedPath<double> raw(stair, c);
  EXPECT_EQ(raw.smoothed().corners_tightened, raw.smoothed().corners);
  c.smoothing.simplify_tolerance = 0.05;  // the steps' corners are 0.035 m off the diagonal
  const lt::TimedPath<double> thin(stair, c);
  EXPECT_EQ(thin.smoothed().corners, 0u);
  EXPECT_NEAR(thin.length(), 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(thin.duration(), thin.length() / 0.3 + 0.3 / 0.3, 1e-9);  // the trapezoid
  EXPECT_GT(raw.duration(), 10 * thin.duration());
  // a real corner survives: 1 m out and 1 m up keeps its fillet
  const lt::TimedPath<double> corner({W{0, 0}, W{0.5, 0.01}, W{1, 0}, W{1, 1}}, c);
  EXPECT_EQ(corner.smoothed().corners, 1u);
  EXPECT_EQ(corner.smoothed().corner_pose[1], 2u);
  c.smoothing.simplify_tolerance = -1;
  EXPECT_EQ(error_of([&] { c.validate(); }),
            "PathSmoothingConfig.simplify_tolerance: must be finite and >= 0 [m] (0: off)");
}
