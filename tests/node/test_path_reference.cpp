// PathReference (include/lpv_tracker/node/path_reference.hpp): the timed reference built from a planner's
// nav_msgs/Path, checked against analytic lines and arcs.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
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
