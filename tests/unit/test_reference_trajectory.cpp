#include <string>

#include "test_support.hpp"

namespace lpv_tracker::test {
namespace {

template <typename S>
ReferenceTrajectoryConfig<S> mixed_config() {
  ReferenceTrajectoryConfig<S> c;
  c.start = Pose2<S>{S(1), S(-2), S(0.3)};
  c.speed_transition_time = S(1.5);
  c.segments = {Segment<S>::line(S(3), S(0.3)), Segment<S>::arc(S(1.5), S(2), S(0.45)),
                Segment<S>::line(S(2), S(0.25)), Segment<S>::arc(S(0.8), S(-4), S(0.35)),
                Segment<S>::line(S(1.5), S(0.5))};
  return c;
}

template <typename S>
class ReferenceTest : public ::testing::Test {};
TYPED_TEST_SUITE(ReferenceTest, Scalars);

TYPED_TEST(ReferenceTest, SingleLineIsConstantSpeedStraightMotion) {
  using S = TypeParam;
  ReferenceTrajectoryConfig<S> c;
  c.start = Pose2<S>{S(1), S(2), S(0.5)};
  c.segments = {Segment<S>::line(S(4), S(0.4))};
  const ReferenceTrajectory<S> r(c);
  EXPECT_NEAR(r.duration(), S(10), Tol<S>::loose);
  EXPECT_NEAR(r.length(), S(4), Tol<S>::tight);
  const auto s = r.evaluate(S(2.5));
  EXPECT_NEAR(s.x, S(1) + S(1) * std::cos(S(0.5)), Tol<S>::loose);
  EXPECT_NEAR(s.y, S(2) + S(1) * std::sin(S(0.5)), Tol<S>::loose);
  EXPECT_NEAR(s.psi, S(0.5), Tol<S>::tight);
  EXPECT_EQ(s.v_r0, S(0.4));
  EXPECT_EQ(s.omega_r, S(0));
  EXPECT_FALSE(s.finished);
  const auto end = r.evaluate(S(11));
  EXPECT_TRUE(end.finished);
  EXPECT_EQ(end.v_r0, S(0));
  EXPECT_NEAR(end.x, S(1) + S(4) * std::cos(S(0.5)), Tol<S>::loose);
}

TYPED_TEST(ReferenceTest, ArcEndsWhereGeometrySays) {
  using S = TypeParam;
  ReferenceTrajectoryConfig<S> c;
  c.segments = {Segment<S>::arc(S(2), pi<S>() / S(2), S(0.5))};
  const ReferenceTrajectory<S> r(c);
  EXPECT_NEAR(r.length(), pi<S>(), Tol<S>::loose);  // R |turn|
  const auto end = r.at_arc_length(r.length(), S(0.5));
  EXPECT_NEAR(end.x, S(2), Tol<S>::loose);
  EXPECT_NEAR(end.y, S(2), Tol<S>::loose);
  EXPECT_NEAR(end.psi, pi<S>() / S(2), Tol<S>::loose);
  const auto mid = r.evaluate(r.duration() / S(2));
  EXPECT_NEAR(mid.omega_r, S(0.25), Tol<S>::tight);  // v / R
  EXPECT_NEAR(mid.curvature, S(0.5), Tol<S>::tight);
  // Every point lies on the circle centred at (0, R).
  for (int i = 0; i <= 20; ++i) {
    const auto p = r.evaluate(r.duration() * S(i) / S(20));
    EXPECT_NEAR(std::hypot(p.x, p.y - S(2)), S(2), Tol<S>::loose);
  }
}

TYPED_TEST(ReferenceTest, RightTurnHasNegativeYawRateAndHeadingWraps) {
  using S = TypeParam;
  ReferenceTrajectoryConfig<S> c;
  c.start.psi = S(3);
  c.segments = {Segment<S>::arc(S(1), S(-2) * pi<S>(), S(0.3))};  // full clockwise circle
  const ReferenceTrajectory<S> r(c);
  const auto s = r.evaluate(S(1));
  EXPECT_LT(s.omega_r, S(0));
  EXPECT_NEAR(s.omega_r, S(-0.3), Tol<S>::tight);
  for (int i = 0; i <= 50; ++i) {
    const S psi = r.evaluate(r.duration() * S(i) / S(50)).psi;
    EXPECT_GT(psi, -pi<S>());
    EXPECT_LE(psi, pi<S>());
  }
  const auto end = r.at_arc_length(r.length(), S(0.3));
  EXPECT_NEAR(end.x, S(0), Tol<S>::loose);
  EXPECT_NEAR(end.y, S(0), Tol<S>::loose);
  EXPECT_NEAR(wrap_angle(end.psi - S(3)), S(0), Tol<S>::loose);
}

// Continuity of position, heading and speed everywhere, sampled finely across every join.
TEST(ReferenceTrajectory, ContinuityAcrossJoins) {
  const ReferenceTrajectory<double> r(mixed_config<double>());
  const double dt = 1e-4;               // [s]
  const double v_max = 0.5;             // [m/s], largest segment speed
  const double w_max = 0.45 / 0.8;      // [rad/s], largest |v kappa|
  const double T = 1.5;                 // [s] ramp time
  const double a_max = 1.5 * 0.25 / T;  // smoothstep peak slope 1.5 dv / T, largest dv = 0.25
  auto prev = r.evaluate(0.0);
  double max_dpos = 0, max_dpsi = 0, max_dv = 0;
  for (double t = dt; t < r.duration(); t += dt) {
    const auto s = r.evaluate(t);
    max_dpos = std::max(max_dpos, std::hypot(s.x - prev.x, s.y - prev.y));
    max_dpsi = std::max(max_dpsi, std::abs(wrap_angle(s.psi - prev.psi)));
    max_dv = std::max(max_dv, std::abs(s.v_r0 - prev.v_r0));
    prev = s;
  }
  EXPECT_LE(max_dpos, v_max * dt * (1 + 1e-9));
  EXPECT_LE(max_dpsi, w_max * dt * (1 + 1e-6));
  EXPECT_LE(max_dv, a_max * dt * (1 + 1e-6));
  // Right at each join (mid-ramp time) the segment index switches and the point is the
  // previous segment's end.
  for (std::size_t i = 1; i < r.size(); ++i) {
    const double tj = r.segment_start_time(i);
    const auto before = r.evaluate(tj - 1e-7), after = r.evaluate(tj + 1e-7);
    EXPECT_EQ(before.segment, i - 1);
    EXPECT_EQ(after.segment, i);
    EXPECT_NEAR(after.s, r.segment_start_arc_length(i), 1e-7);
    const Pose2<double>& p = r.segment_start(i);
    EXPECT_NEAR(before.x, p.x, 1e-7);
    EXPECT_NEAR(before.y, p.y, 1e-7);
    EXPECT_NEAR(wrap_angle(after.psi - p.psi), 0.0, 1e-6);
    // The speed at the join is the mean of the two segment speeds (ramp centred on the join).
    const auto& segs = r.config().segments;
    EXPECT_NEAR(after.v_r0, 0.5 * (segs[i - 1].v_r0 + segs[i].v_r0), 1e-6);
  }
}

// Speed ramps are smooth: the acceleration (finite difference of v_r0) is continuous too.
TEST(ReferenceTrajectory, SpeedRampsHaveContinuousAcceleration) {
  const ReferenceTrajectory<double> r(mixed_config<double>());
  const double dt = 1e-3;
  double prev_a = 0, max_da = 0;
  for (double t = dt; t < r.duration() - dt; t += dt) {
    const double a = (r.evaluate(t + dt).v_r0 - r.evaluate(t - dt).v_r0) / (2 * dt);
    max_da = std::max(max_da, std::abs(a - prev_a));
    prev_a = a;
  }
  // Smoothstep jerk peaks at 6 dv / T^2 = 0.67 m/s^3 here; a jump would be ~ dv/T = 0.17 m/s^2.
  EXPECT_LT(max_da, 6 * 0.25 / (1.5 * 1.5) * dt * 1.01);
}

// Arc length: the chord sum of a fine sampling and the time integral of v_r0 both equal
// length(), and the sample's s matches the integral of its own speed.
TEST(ReferenceTrajectory, ArcLengthMatchesSpeedIntegralAndGeometry) {
  const auto cfg = mixed_config<double>();
  const ReferenceTrajectory<double> r(cfg);
  double expected = 0;
  for (const auto& s : cfg.segments) expected += s.path_length();
  EXPECT_NEAR(r.length(), expected, 1e-12);
  EXPECT_NEAR(expected, 3 + 1.5 * 2 + 2 + 0.8 * 4 + 1.5, 1e-12);
  const double dt = 1e-3;
  double chord_sum = 0, speed_integral = 0;
  auto prev = r.evaluate(0);
  for (double t = dt; t <= r.duration() + 0.5 * dt; t += dt) {
    const double tt = std::min(t, r.duration() - 1e-12);
    const auto s = r.evaluate(tt);
    chord_sum += std::hypot(s.x - prev.x, s.y - prev.y);
    speed_integral += 0.5 * (s.v_r0 + prev.v_r0) * (tt - (t - dt));
    EXPECT_NEAR(s.s - prev.s, 0.5 * (s.v_r0 + prev.v_r0) * (tt - (t - dt)), 1e-8);
    prev = s;
  }
  EXPECT_NEAR(chord_sum, r.length(), 1e-5);
  EXPECT_NEAR(speed_integral, r.length(), 1e-5);
}

TEST(ReferenceTrajectory, OutOfRangeTimes) {
  const ReferenceTrajectory<double> r(mixed_config<double>());
  const auto start = r.evaluate(-1.0);
  EXPECT_DOUBLE_EQ(start.x, 1.0);
  EXPECT_DOUBLE_EQ(start.y, -2.0);
  EXPECT_DOUBLE_EQ(start.v_r0, 0.3);
  EXPECT_FALSE(start.finished);
  const auto nan = r.evaluate(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isfinite(nan.x) && std::isfinite(nan.v_r0));
  EXPECT_TRUE(r.evaluate(r.duration()).finished);
  EXPECT_EQ(r.evaluate(r.duration() + 5).segment, r.size() - 1);
  const auto samples = r.sample(0.1);
  ASSERT_GE(samples.size(), 2u);
  EXPECT_NEAR(samples.back().s, r.length(), 1e-12);
  EXPECT_THROW(r.sample(0.0), std::invalid_argument);
}

TEST(ReferenceTrajectory, ValidationNamesTheField) {
  auto expect_field = [](ReferenceTrajectoryConfig<double> c, const std::string& field) {
    try {
      ReferenceTrajectory<double> r(c);
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  ReferenceTrajectoryConfig<double> c;
  expect_field(c, "segments");
  c.segments = {Segment<double>::line(1.0, -0.2)};
  expect_field(c, "segments[0].v_r0");
  c.segments = {Segment<double>::line(1.0, 0.2), Segment<double>::arc(0.0, 1.0, 0.2)};
  expect_field(c, "segments[1].radius");
  c.segments = {Segment<double>::line(1.0, 0.2), Segment<double>::arc(1.0, 0.0, 0.2)};
  expect_field(c, "segments[1].turn");
  c.segments = {Segment<double>::line(1.0, 0.2)};
  c.speed_transition_time = -1;
  expect_field(c, "speed_transition_time");
  // A 0.1 m segment cannot hold the halves of two 2 s ramps at ~0.4 m/s.
  c.speed_transition_time = 2;
  c.segments = {Segment<double>::line(2.0, 0.3), Segment<double>::line(0.1, 0.5),
                Segment<double>::line(2.0, 0.3)};
  expect_field(c, "segments[1]");
}

TEST(ReferenceTrajectory, StepSpeedChangeWhenTransitionTimeIsZero) {
  ReferenceTrajectoryConfig<double> c;
  c.speed_transition_time = 0;
  c.segments = {Segment<double>::line(1.0, 0.25), Segment<double>::line(1.0, 0.5)};
  const ReferenceTrajectory<double> r(c);
  EXPECT_NEAR(r.duration(), 4.0 + 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.evaluate(3.9).v_r0, 0.25);
  EXPECT_DOUBLE_EQ(r.evaluate(4.1).v_r0, 0.5);
  EXPECT_NEAR(r.evaluate(5.0).x, 1.5, 1e-12);
}

TEST(ReferenceTrajectory, StartAndStopRampsFromAndToRest) {
  // 2 m at 0.4 m/s with 1 s ramps from and to rest: each ramp covers 0.4 * 1 / 2 = 0.2 m, so
  // the cruise is 1.6 m (4 s) and the run 1 + 4 + 1 = 6 s.
  ReferenceTrajectoryConfig<double> c;
  c.start_stop_time = 1.0;
  c.segments = {Segment<double>::line(2.0, 0.4)};
  const ReferenceTrajectory<double> r(c);
  EXPECT_NEAR(r.duration(), 6.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.start_ramp_end(), 1.0);
  EXPECT_NEAR(r.stop_ramp_start(), 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.evaluate(0.0).v_r0, 0.0);
  EXPECT_NEAR(r.evaluate(0.5).v_r0, 0.2, 1e-12);  // smoothstep midpoint
  EXPECT_NEAR(r.evaluate(1.0).s, 0.2, 1e-12);
  EXPECT_NEAR(r.evaluate(3.0).v_r0, 0.4, 1e-12);
  EXPECT_NEAR(r.evaluate(5.0).s, 1.8, 1e-12);
  EXPECT_NEAR(r.evaluate(5.5).v_r0, 0.2, 1e-12);
  EXPECT_NEAR(r.evaluate(6.0 - 1e-9).v_r0, 0.0, 1e-6);
  EXPECT_NEAR(r.evaluate(6.0 - 1e-9).s, 2.0, 1e-9);
  // The speed is continuous: no step at either end.
  double max_jump = 0;
  for (double t = 0.0; t < 6.0; t += 1e-3)
    max_jump = std::max(max_jump, std::abs(r.evaluate(t + 1e-3).v_r0 - r.evaluate(t).v_r0));
  EXPECT_LT(max_jump, 1e-3);
  // Without it the paper's step start stays.
  c.start_stop_time = 0.0;
  EXPECT_DOUBLE_EQ(ReferenceTrajectory<double>(c).evaluate(0.0).v_r0, 0.4);
  c.start_stop_time = -1.0;
  EXPECT_THROW(ReferenceTrajectory<double>{c}, std::invalid_argument);
  // A segment too short for the ramps is refused.
  c.start_stop_time = 20.0;
  EXPECT_THROW(ReferenceTrajectory<double>{c}, std::invalid_argument);
}

}  // namespace
}  // namespace lpv_tracker::test
