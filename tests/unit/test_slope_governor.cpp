// The slope speed governor (slope_governor.hpp): the limits against hand-computed answers of
// its model (docs/design.md section 3.12), and the time scaling of the reference.
#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// The default robot's statics (config/robots/default.yaml comment): d = 0.055, h = 0.062,
/// c = 0.33 m, 6.8 kg, r = 0.075 m; no margins.
SlopeGovernorConfig<double> plain(double mu, double torque) {
  SlopeGovernorConfig<double> c;
  c.mass = 6.8;
  c.wheel_radius = 0.075;
  c.max_wheel_torque = torque;
  c.com_ahead = 0.055;
  c.com_height = 0.062;
  c.caster_ahead = 0.33;
  c.friction = mu;
  c.torque_margin = 1.0;
  c.friction_margin = 1.0;
  c.stop_distance = 0.1;
  return c;
}

TEST(SlopeLimits, FrictionNeededOn30DegMatchesTheRobotFileStatics) {
  // mu >= sin / (cos (1 - d/c) + sin h/c) = 0.6130 climbing, sin / (cos (1 - d/c) - sin h/c)
  // = 0.7965 descending (the robot file quotes 0.613 and 0.796).
  const double up = 0.5 / (std::cos(30 * kDeg) * (1 - 0.055 / 0.33) + 0.5 * 0.062 / 0.33);
  const double down = 0.5 / (std::cos(30 * kDeg) * (1 - 0.055 / 0.33) - 0.5 * 0.062 / 0.33);
  EXPECT_NEAR(up, 0.6130, 1e-4);
  EXPECT_NEAR(down, 0.7965, 1e-4);
  EXPECT_TRUE(slope_limits(plain(up + 1e-3, 3.0), 30 * kDeg).holdable);
  EXPECT_FALSE(slope_limits(plain(up - 1e-3, 3.0), 30 * kDeg).holdable);
  EXPECT_TRUE(slope_limits(plain(down + 1e-3, 3.0), -30 * kDeg).holdable);
  EXPECT_FALSE(slope_limits(plain(down - 1e-3, 3.0), -30 * kDeg).holdable);
  // at the threshold the traction bound is g sin(theta) exactly
  EXPECT_NEAR(slope_limits(plain(up, 3.0), 30 * kDeg).accel_max, 0.0, 1e-9);
  EXPECT_NEAR(slope_limits(plain(down, 3.0), -30 * kDeg).accel_min, 0.0, 1e-9);
}

TEST(SlopeLimits, WeakMotorsClimbUpTo23Point6Deg) {
  // 2 tau / (m r) = 3.9216 m/s^2 = g sin(theta_max): theta_max = asin(0.39976) = 23.56 deg
  const auto weak = plain(1.0, 1.0);
  EXPECT_TRUE(slope_limits(weak, 23.5 * kDeg).holdable);
  EXPECT_FALSE(slope_limits(weak, 23.7 * kDeg).holdable);
  // on 15 deg: accel in [-3.9216 - 2.5390, 3.9216 - 2.5390], both torque-bound
  const SlopeLimits<double> l = slope_limits(weak, 15 * kDeg);
  const double u = 2.0 * 1.0 / (6.8 * 0.075), gs = 9.81 * std::sin(15 * kDeg);
  EXPECT_NEAR(l.accel_max, u - gs, 1e-12);
  EXPECT_NEAR(l.accel_min, -u - gs, 1e-12);
  EXPECT_NEAR(l.speed_max, std::sqrt(2.0 * (u + gs) * 0.1), 1e-12);
  // the margin scales the usable torque: 0.9 -> asin(0.9 * 0.39976) = 21.07 deg
  auto margin = weak;
  margin.torque_margin = 0.9;
  EXPECT_TRUE(slope_limits(margin, 21.0 * kDeg).holdable);
  EXPECT_FALSE(slope_limits(margin, 21.2 * kDeg).holdable);
}

TEST(SlopeLimits, FlatGroundBrakesLessThanItAcceleratesBecauseTheLoadMovesToTheCaster) {
  // mu = 0.6: u <= mu g (1 - d/c) / (1 - mu h/c) = 5.528, -u <= mu g (1 - d/c) / (1 + mu h/c)
  // = 4.408 (torque: 11.76; caster lifting: 8.70)
  const SlopeLimits<double> l = slope_limits(plain(0.6, 3.0), 0.0);
  const double g = 9.81 * (1 - 0.055 / 0.33), hc = 0.062 / 0.33;
  EXPECT_NEAR(l.accel_max, 0.6 * g / (1 - 0.6 * hc), 1e-12);
  EXPECT_NEAR(l.accel_min, -0.6 * g / (1 + 0.6 * hc), 1e-12);
  EXPECT_NEAR(l.accel_max, 5.528, 1e-3);
  EXPECT_NEAR(l.accel_min, -4.408, 1e-3);
  EXPECT_TRUE(l.holdable);
  // mu = 1: the friction would allow 10.07, but the caster lifts first: u <= g d / h = 8.702
  EXPECT_NEAR(slope_limits(plain(1.0, 3.0), 0.0).accel_max, 9.81 * 0.055 / 0.062, 1e-12);
  EXPECT_NEAR(slope_limits(plain(1.0, 3.0), 0.0).accel_min, -g / (1 + hc), 1e-12);
}

TEST(SlopeLimits, NonFiniteSlopeIsNotHoldable) {
  const SlopeLimits<double> l = slope_limits(plain(1.0, 3.0), std::nan(""));
  EXPECT_FALSE(l.holdable);
  EXPECT_EQ(l.speed_max, 0.0);
}

TEST(SlopeGovernorConfig, ValidateNamesTheField) {
  auto expect_field = [](SlopeGovernorConfig<double> c, const char* field) {
    try {
      c.validate();
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("SlopeGovernorConfig.") + field),
                std::string::npos)
          << e.what();
    }
  };
  SlopeGovernorConfig<double> c;
  EXPECT_NO_THROW(c.validate());
  auto bad = c;
  bad.friction = 0.0;
  expect_field(bad, "friction");
  bad = c;
  bad.torque_margin = 1.5;
  expect_field(bad, "torque_margin");
  bad = c;
  bad.com_ahead = 0.4;  // beyond the caster
  expect_field(bad, "com_ahead");
  bad = c;
  bad.stop_distance = std::nan("");
  expect_field(bad, "stop_distance");
  bad = c;
  bad.caster_ahead = 0.0;
  expect_field(bad, "caster_ahead");
}

ReferenceTrajectory<double> line_and_arc() {
  ReferenceTrajectoryConfig<double> rc;
  rc.segments = {Segment<double>::line(2.0, 0.3), Segment<double>::arc(0.5, 1.0, 0.25),
                 Segment<double>::line(1.0, 0.3)};
  return ReferenceTrajectory<double>(rc);
}

TEST(SlopeGovernor, OnFeasibleGroundTheReferenceIsUnchanged) {
  const auto ref = line_and_arc();
  SlopeGovernor<double> gov(plain(1.0, 3.0));
  const double dt = 0.01;
  for (int k = 0; k < 1500; ++k) {
    const GovernedReference<double> g = gov.step(ref, 10 * kDeg, dt);
    const ReferenceSample<double> r = ref.evaluate(k * dt);
    ASSERT_EQ(g.scale, 1.0);
    ASSERT_FALSE(g.limited);
    ASSERT_NEAR(g.sample.x, r.x, 1e-9);
    ASSERT_NEAR(g.sample.y, r.y, 1e-9);
    ASSERT_NEAR(g.sample.v_r0, r.v_r0, 1e-12);
    ASSERT_NEAR(g.sample.omega_r, r.omega_r, 1e-12);
  }
}

TEST(SlopeGovernor, AnInfeasibleSlopeStopsTheReferenceAtTheCapAndHoldsIt) {
  const auto ref = line_and_arc();
  auto cfg = plain(1.0, 1.0);  // weak motors: 23.6 deg at most
  cfg.max_acceleration = 0.5;
  SlopeGovernor<double> gov(cfg);
  const double dt = 0.01;
  for (int k = 0; k < 100; ++k) gov.step(ref, 0.0, dt);  // 1 s at 0.3 m/s
  const double s_start = gov.step(ref, 30 * kDeg, dt).sample.s;
  double v_prev = 0.3, s_end = 0, t_stop = 0;
  for (int k = 1; k < 200; ++k) {
    const GovernedReference<double> g = gov.step(ref, 30 * kDeg, dt);
    EXPECT_TRUE(g.infeasible);
    // braking at the cap, 0.5 m/s^2 (the climb brakes harder than that by itself)
    EXPECT_LE(v_prev - g.sample.v_r0, 0.5 * dt + 1e-12);
    EXPECT_GE(g.sample.v_r0, 0.0);
    if (g.sample.v_r0 == 0.0 && t_stop == 0.0) t_stop = k * dt;
    v_prev = g.sample.v_r0;
    s_end = g.sample.s;
  }
  EXPECT_NEAR(t_stop, 0.3 / 0.5, 0.02);                       // v / a
  EXPECT_NEAR(s_end - s_start, 0.3 * 0.3 / (2 * 0.5), 0.005);  // v^2 / 2a = 9 cm
  EXPECT_EQ(gov.scale(), 0.0);
  // feasible again: back to full speed at the cap
  double v = 0;
  int steps = 0;
  while (v < 0.3 - 1e-12 && steps < 200) {
    v = gov.step(ref, 0.0, dt).sample.v_r0;
    ++steps;
  }
  EXPECT_NEAR(steps * dt, 0.3 / 0.5, 0.02);
}

TEST(SlopeGovernor, SpeedIsCappedToStopWithinTheStopDistance) {
  const auto ref = line_and_arc();
  auto cfg = plain(1.0, 3.0);
  cfg.stop_distance = 0.002;  // 2 mm
  SlopeGovernor<double> gov(cfg);
  const SlopeLimits<double> l = slope_limits(cfg, -20 * kDeg);
  ASSERT_TRUE(l.holdable);
  ASSERT_LT(l.speed_max, 0.3);
  double v = 0;
  for (int k = 0; k < 300; ++k) v = gov.step(ref, -20 * kDeg, 0.01).sample.v_r0;
  EXPECT_NEAR(v, l.speed_max, 1e-9);
  EXPECT_NEAR(l.speed_max, std::sqrt(2.0 * -l.accel_min * 0.002), 1e-12);
}

TEST(SlopeGovernor, NonFiniteSlopeStopsAndNothingIsNaN) {
  const auto ref = line_and_arc();
  SlopeGovernor<double> gov(plain(1.0, 3.0));
  double v = 1;
  for (int k = 0; k < 200; ++k) {
    const GovernedReference<double> g = gov.step(ref, std::nan(""), 0.01);
    ASSERT_TRUE(std::isfinite(g.sample.x) && std::isfinite(g.sample.v_r0));
    v = g.sample.v_r0;
  }
  EXPECT_EQ(v, 0.0);
  // dt <= 0: no advance
  const double tau = gov.reference_time();
  gov.step(ref, 0.0, -1.0);
  EXPECT_EQ(gov.reference_time(), tau);
}

}  // namespace
}  // namespace lpv_tracker::test
