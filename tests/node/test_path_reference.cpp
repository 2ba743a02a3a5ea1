// PathReference (include/lpv_tracker/node/path_reference.hpp): the timed reference built from a planner's
// nav_msgs/Path, checked against analytic lines and arcs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lpv_tracker/node/path_reference.hpp"

namespace lr = lpv_tracker::node;

namespace {
constexpr double kTol = 1e-12;  // [m, rad, m/s]: exact arithmetic on these inputs
constexpr double kPi = 3.14159265358979323846;

/// Poses on a circle of radius R (centre (0, R), start at the origin heading +x), every dt,
/// at angular rate w.
std::vector<lr::TimedPose> arc(double R, double w, double dt, int n) {
  std::vector<lr::TimedPose> p;
  for (int k = 0; k <= n; ++k) {
    const double a = w * k * dt;
    p.push_back({10.0 + k * dt, R * std::sin(a), R - R * std::cos(a), a});
  }
  return p;
}
}  // namespace

TEST(PathReference, StraightLineAtConstantSpeed) {
  const lr::PathReference ref({{1.0, 0.0, 0.0, 0.0}, {3.0, 0.8, 0.0, 0.0}});  // 0.4 m/s
  const auto r = ref.evaluate(2.5);
  EXPECT_NEAR(r.x, 0.6, kTol);
  EXPECT_NEAR(r.y, 0.0, kTol);
  EXPECT_NEAR(r.v_r0, 0.4, kTol);
  EXPECT_NEAR(r.omega_r, 0.0, kTol);
  EXPECT_NEAR(r.s, 0.6, kTol);
  EXPECT_FALSE(r.finished);
}

TEST(PathReference, HoldsTheStartBeforeAndFinishesAfter) {
  const lr::PathReference ref({{1.0, 0.5, 0.2, 0.3}, {2.0, 1.0, 0.2, 0.3}});
  const auto before = ref.evaluate(0.0);
  EXPECT_EQ(before.x, 0.5);
  EXPECT_EQ(before.v_r0, 0.0);
  EXPECT_FALSE(before.finished);
  const auto nan = ref.evaluate(NAN);
  EXPECT_EQ(nan.x, 0.5);
  const auto after = ref.evaluate(5.0);
  EXPECT_EQ(after.x, 1.0);
  EXPECT_EQ(after.v_r0, 0.0);
  EXPECT_EQ(after.omega_r, 0.0);
  EXPECT_TRUE(after.finished);
}

TEST(PathReference, ArcGivesItsRateAndCurvature) {
  const double R = 0.5, w = 0.6, dt = 0.05;  // v = R w = 0.3 m/s
  const lr::PathReference ref(arc(R, w, dt, 40));
  const auto r = ref.evaluate(10.0 + 0.5 * 40 * dt + 0.3 * dt);
  EXPECT_NEAR(r.omega_r, w, kTol);
  // chord speed = 2 R sin(w dt / 2) / dt: the polyline's, O((w dt)^2) below R w
  EXPECT_NEAR(r.v_r0, 2 * R * std::sin(w * dt / 2) / dt, 1e-12);
  EXPECT_NEAR(r.curvature, 1.0 / R, 1e-3);
  // position on the chord, heading interpolated at the constant rate
  EXPECT_NEAR(r.psi, w * (0.5 * 40 * dt + 0.3 * dt), 1e-12);
  EXPECT_LT(std::hypot(r.x, r.y - R) - R, 0.0);  // chords lie inside the circle
  EXPECT_GT(std::hypot(r.x, r.y - R) - R, -R * (1 - std::cos(w * dt / 2)) - kTol);
}

TEST(PathReference, HeadingWrapsAcrossPi) {
  const lr::PathReference ref({{0.0, 0.0, 0.0, kPi - 0.1}, {1.0, -0.1, 0.0, -kPi + 0.1}});
  const auto r = ref.evaluate(0.5);
  EXPECT_NEAR(r.omega_r, 0.2, kTol);  // +0.2 rad through pi, not -6.08 rad the long way
  EXPECT_NEAR(std::abs(r.psi), kPi, kTol);
  EXPECT_NEAR(r.v_r0, -0.1 * std::cos(kPi), kTol);  // 0.1 m/s forward along heading ~ pi
}

TEST(PathReference, ReversingIsANegativeSpeed) {
  const lr::PathReference ref({{0.0, 1.0, 0.0, 0.0}, {1.0, 0.8, 0.0, 0.0}});
  EXPECT_NEAR(ref.evaluate(0.5).v_r0, -0.2, kTol);
}

TEST(PathReference, RejectsBadPaths) {
  EXPECT_THROW(lr::PathReference({{0.0, 0.0, 0.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(lr::PathReference({{1.0, 0.0, 0.0, 0.0}, {1.0, 1.0, 0.0, 0.0}}),
               std::invalid_argument);
  EXPECT_THROW(lr::PathReference({{0.0, 0.0, 0.0, 0.0}, {1.0, NAN, 0.0, 0.0}}),
               std::invalid_argument);
  try {
    lr::PathReference({{0.0, 0.0, 0.0, 0.0}, {1.0, 1.0, 0.0, 0.0}, {0.5, 2.0, 0.0, 0.0}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("poses[2]: stamp does not increase"), std::string::npos);
  }
}

// --- make_path_reference: timed and untimed (planner) paths -----------------------------------

namespace {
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

/// A navfn-style path: every pose stamped `t` (NaN: unset), identity orientations, up an L.
std::vector<lr::TimedPose> planner_path(double t) {
  std::vector<lr::TimedPose> p;
  for (int k = 0; k <= 20; ++k) p.push_back({t, 0.1 * k, 0.0, 0.0});
  for (int k = 1; k <= 15; ++k) p.push_back({t, 2.0, 0.1 * k, 0.0});
  return p;
}

lpv_tracker::PathTimingConfig<double> timing() {
  lpv_tracker::PathTimingConfig<double> c;
  c.max_velocity = 0.4;
  c.max_acceleration = 0.4;
  c.max_angular_velocity = 0.6;
  c.smoothing.max_curvature = 2.0;
  return c;
}
}  // namespace

TEST(MakePathReference, TimedPathIsExactlyTheInterpolation) {
  const std::vector<lr::TimedPose> poses = arc(1.5, 0.2, 0.1, 30);
  const lr::PathReference direct(poses);
  const lr::PathReference made = lr::make_path_reference(poses, timing(), 99.0);
  EXPECT_TRUE(made.timed());
  EXPECT_EQ(made.timing(), nullptr);
  EXPECT_EQ(made.start_time(), direct.start_time());
  EXPECT_EQ(made.end_time(), direct.end_time());
  for (double t = 9.5; t < 14.0; t += 0.037) {
    const auto a = direct.evaluate(t), b = made.evaluate(t);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.psi, b.psi);
    EXPECT_EQ(a.v_r0, b.v_r0);
    EXPECT_EQ(a.omega_r, b.omega_r);
  }
}

TEST(MakePathReference, UntimedPathIsTimeParameterisedFromStartTime) {
  for (const double stamp : {7.25, double(NAN)}) {  // all equal (navfn), or all unset
    const lr::PathReference ref = lr::make_path_reference(planner_path(stamp), timing(), 40.0);
    ASSERT_FALSE(ref.timed()) << stamp;
    ASSERT_NE(ref.timing(), nullptr);
    EXPECT_EQ(ref.start_time(), 40.0);
    EXPECT_NEAR(ref.end_time(), 40.0 + ref.timing()->duration(), 1e-12);
    EXPECT_EQ(ref.timing()->smoothed().corners, 1u);  // the collinear poses merged
    const auto before = ref.evaluate(39.0);
    EXPECT_EQ(before.x, 0.0);
    EXPECT_EQ(before.v_r0, 0.0);  // at rest until the start
    EXPECT_FALSE(before.finished);
    // headings from the geometry, not the identity orientations: +y on the second leg
    const auto late = ref.evaluate(ref.end_time() - 1.0);
    EXPECT_NEAR(late.psi, kPi / 2, 1e-9);
    EXPECT_NEAR(late.x, 2.0, 1e-9);
    double v_top = 0.0;
    for (double t = 40.0; t < ref.end_time(); t += 0.01) {
      const auto r = ref.evaluate(t);
      v_top = std::max(v_top, r.v_r0);
      EXPECT_LE(r.v_r0, 0.4 + 1e-12);
      EXPECT_LE(std::abs(r.omega_r), 0.6 + 1e-12);
    }
    EXPECT_NEAR(v_top, 0.4, 1e-9);
    const auto end = ref.evaluate(ref.end_time());
    EXPECT_TRUE(end.finished);
    EXPECT_NEAR(end.x, 2.0, 1e-9);
    EXPECT_NEAR(end.y, 1.5, 1e-9);
    EXPECT_EQ(end.v_r0, 0.0);
  }
}

TEST(MakePathReference, MixedStampsAreRejectedNamingThePose) {
  std::vector<lr::TimedPose> p = planner_path(3.0);
  p[4].t = NAN;
  EXPECT_EQ(error_of([&] { lr::make_path_reference(p, timing(), 0.0); }),
            "path: poses[4]: stamp unset (0) while poses[0]'s is set: stamp every pose, "
            "increasing (a timed path), or none / all alike (untimed)");
  p = planner_path(NAN);
  p[2].t = 1.0;
  EXPECT_EQ(error_of([&] { lr::make_path_reference(p, timing(), 0.0); }),
            "path: poses[2]: stamp set while poses[0]'s is unset (0): stamp every pose, "
            "increasing (a timed path), or none / all alike (untimed)");
  p = planner_path(3.0);
  for (std::size_t i = 0; i < 5; ++i) p[i].t = 3.0 + 0.1 * double(i);  // timed, then equal
  EXPECT_EQ(error_of([&] { lr::make_path_reference(p, timing(), 0.0); }),
            "path: poses[5]: stamp does not increase (timed: increasing throughout; untimed: all "
            "equal or unset)");
  p = planner_path(3.0);
  p[1].t = 3.5;  // equal after a step up
  EXPECT_EQ(error_of([&] { lr::make_path_reference(p, timing(), 0.0); }).rfind("path: poses[2]:", 0),
            0u);
}

TEST(MakePathReference, BadUntimedGeometryNamesThePoseAndField) {
  std::vector<lr::TimedPose> p = planner_path(3.0);
  p[7].y = NAN;
  EXPECT_EQ(error_of([&] { lr::make_path_reference(p, timing(), 0.0); }),
            "path: poses[7].y: must be finite [m]");
  EXPECT_EQ(error_of([] {
              lr::make_path_reference({{1.0, 0.5, 0.5, 0.0}, {1.0, 0.5, 0.5, 0.0}}, timing(), 0.0);
            }),
            "path: all poses within duplicate_tolerance of poses[0]: the path has no length");
  EXPECT_EQ(error_of([] { lr::make_path_reference({{1.0, 0.5, 0.5, 0.0}}, timing(), 0.0); }),
            "path: needs at least two poses");
  EXPECT_EQ(error_of([] { lr::make_path_reference(planner_path(1.0), timing(), NAN); }),
            "path: start_time must be finite [s]");
}
