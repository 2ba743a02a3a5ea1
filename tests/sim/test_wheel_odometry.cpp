// Wheel odometry: analytic paths, the tilt correction, and on the ODE plant over a ramp.
#include <gtest/gtest.h>

#include <cmath>

#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/wheel_odometry.hpp"
#include "sim_test_support.hpp"

namespace lpv_tracker {
namespace {

using sim::test::deg;

WheelOdometryConfig<double> config(bool tilt) {
  WheelOdometryConfig<double> c;
  c.wheel_radius = 0.1;
  c.track_width = 0.5;
  c.tilt_correction = tilt;
  return c;
}

TEST(WheelOdometry, StraightLineAndArcAreExact) {
  WheelOdometry<double> odo(config(false));
  for (int k = 0; k < 100; ++k) odo.update_increments(0.1, 0.1, 0.0);  // 100 * 0.01 m
  EXPECT_NEAR(odo.pose().x, 1.0, 1e-12);
  EXPECT_NEAR(odo.pose().y, 0.0, 1e-12);

  // Constant increments d_r > d_l: a circle of radius R = b/2 (d_r + d_l)/(d_r - d_l).
  WheelOdometry<double> arc(config(false));
  const double dl = 0.08, dr = 0.12;
  const double R = 0.5 / 2.0 * (dr + dl) / (dr - dl);  // 1.25 m
  const double dpsi = 0.1 * (dr - dl) / 0.5;
  const int n = 200;
  for (int k = 0; k < n; ++k) arc.update_increments(dl, dr, 0.0);
  const double psi = n * dpsi;
  EXPECT_NEAR(arc.pose().x, R * std::sin(psi), 1e-9);
  EXPECT_NEAR(arc.pose().y, R * (1.0 - std::cos(psi)), 1e-9);
  EXPECT_NEAR(arc.pose().psi, wrap_angle(psi), 1e-12);
  EXPECT_NEAR(arc.distance(), n * 0.1 * (dl + dr) / 2.0, 1e-12);
}

TEST(WheelOdometry, TiltCorrectionProjectsOntoTheGround) {
  const double theta = deg(25);
  WheelOdometry<double> plain(config(false)), tilted(config(true));
  for (int k = 0; k < 50; ++k) {
    plain.update_increments(0.2, 0.2, theta);
    tilted.update_increments(0.2, 0.2, theta);
  }
  const double s = 50 * 0.1 * 0.2;  // along the slope [m]
  EXPECT_NEAR(plain.pose().x, s, 1e-12);
  EXPECT_NEAR(tilted.pose().x, s * std::cos(theta), 1e-12);
  EXPECT_NEAR(tilted.pose().z, s * std::sin(theta), 1e-12);
  EXPECT_NEAR(plain.pose().z, 0.0, 1e-12);
  // A turn in the tilted plane projects to a larger ground-plane heading change (zero roll).
  WheelOdometry<double> turn(config(true));
  turn.update_increments(-0.1, 0.1, theta);
  EXPECT_NEAR(turn.pose().psi, 0.1 * 0.2 / 0.5 / std::cos(theta), 1e-12);
}

TEST(WheelOdometry, AbsoluteAnglesLatchFirstAndIgnoreNonFinite) {
  WheelOdometry<double> odo(config(false));
  EXPECT_TRUE(odo.update_angles(5.0, 7.0, 0.0));  // latches only
  EXPECT_NEAR(odo.pose().x, 0.0, 1e-15);
  EXPECT_TRUE(odo.update_angles(6.0, 8.0, 0.0));
  EXPECT_NEAR(odo.pose().x, 0.1, 1e-12);
  EXPECT_FALSE(odo.update_angles(NAN, 8.0, 0.0));
  EXPECT_FALSE(odo.update_increments(0.1, INFINITY, 0.0));
  WheelOdometry<double> tilt(config(true));
  EXPECT_FALSE(tilt.update_increments(0.1, 0.1, NAN));
  EXPECT_NEAR(odo.pose().x, 0.1, 1e-12);
  WheelOdometryConfig<double> bad = config(true);
  bad.track_width = 0.0;
  EXPECT_THROW(WheelOdometry<double>{bad}, std::invalid_argument);
}

TEST(WheelOdometry, InstantiatesWithFloat) {
  WheelOdometryConfig<float> c;
  c.wheel_radius = 0.1f;
  c.track_width = 0.5f;
  WheelOdometry<float> odo(c);
  odo.update_increments(1.0f, 1.0f, 0.5f);
  EXPECT_NEAR(odo.pose().x, 0.1f * std::cos(0.5f), 1e-6f);
}

// On the simulated robot climbing the paper ramp, with the true pitch as theta_hat: the
// tilt-corrected odometry follows the ground-plane position, the planar one overshoots by the
// along-slope excess (1/cos - 1 of every metre on the slopes).
TEST(WheelOdometry, TiltCorrectionBeatsPlanarOnTheRamp) {
  const sim::RobotParams robot;
  sim::Plant plant(robot, sim::test::paper_climb(), sim::PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  WheelOdometryConfig<double> c;
  c.wheel_radius = robot.wheel_radius;
  c.track_width = robot.track;
  c.tilt_correction = true;
  WheelOdometry<double> corrected(c);
  c.tilt_correction = false;
  WheelOdometry<double> planar(c);
  const double w = 0.45 / robot.wheel_radius;
  plant.set_wheel_speed_targets(w, w);
  for (int k = 0; k < 850; ++k) {
    plant.step(0.01);
    const sim::PlantState& s = plant.state();
    corrected.update_angles(s.left.angle, s.right.angle, s.pitch);
    planar.update_angles(s.left.angle, s.right.angle, s.pitch);
  }
  const sim::PlantState& s = plant.state();
  ASSERT_GT(s.position.x(), 3.0);  // on the plateau
  const double err_corrected = std::abs(corrected.pose().x - s.position.x());
  const double err_planar = std::abs(planar.pose().x - s.position.x());
  // Along-slope excess of the 15/30/15 deg sections: 0.8 (1/cos15 - 1) + (1/cos30 - 1) = 0.18 m.
  EXPECT_NEAR(err_planar, 0.8 * (1 / std::cos(deg(15)) - 1) + (1 / std::cos(deg(30)) - 1), 0.02);
  // Not zero: across each crease the chassis pitch (what theta_hat measures) differs from the
  // slope under the wheels while the caster is on the other plane, for ~0.3 m of travel.
  // Measured 0.012 m after the four creases.
  EXPECT_LT(err_corrected, 0.02);
  EXPECT_LT(err_corrected, 0.1 * err_planar);
  EXPECT_NEAR(corrected.pose().z, s.position.z(), 0.01);
}

}  // namespace
}  // namespace lpv_tracker
