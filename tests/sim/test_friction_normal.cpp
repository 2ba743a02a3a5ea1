// PlantConfig::friction_normal: which normal force N bounds each contact's friction pyramid
// (|f1|, |f2| <= mu N), and the convergence in physics_dt that follows from it
// (docs/experiments.md, "The friction bound and physics_dt").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lpv_tracker/sim/plant.hpp"
#include "shipped_config.hpp"
#include "sim_test_support.hpp"

namespace lpv_tracker {
namespace sim {
namespace {

using test::deg;
using FrictionNormal = PlantConfig::FrictionNormal;

/// Yaw [deg] after paper_ramps' push (45 N along body +y at (0.30, 0, 0.08) m for 0.2 s) on flat
/// ground, open loop: both wheels held at 6 rad/s (0.45 m/s), the push 1 s after the start and
/// 0.8 s to settle. The wheels slide (the yaw torque exceeds what friction holds) and the robot
/// turns by about 36 deg; the motors stay below their torque limit.
double yaw_after_push(FrictionNormal mode, double physics_dt) {
  const RobotParams robot;
  PlantConfig cfg;
  cfg.physics_dt = physics_dt;
  cfg.friction_normal = mode;
  Plant plant(robot, Terrain{}, cfg, {0.0, 0.0, 0.0}, 1);
  plant.set_wheel_speed_targets(6.0, 6.0);
  plant.step(1.0);
  Disturbance push;
  push.kind = Disturbance::Kind::force;
  push.time = plant.time();
  push.vector = {0.0, 45.0, 0.0};  // [N]
  push.duration = 0.2;             // [s]
  push.frame = Disturbance::Frame::body;
  push.point = {0.30, 0.0, 0.08};  // base_link [m]
  plant.schedule(push);
  plant.step(1.0);
  EXPECT_LT(std::abs(plant.state().left.torque), robot.wheel_max_torque);
  return plant.state().yaw / deg(1.0);
}

struct Steps {
  double coarse, middle, fine;  // yaw at physics_dt 2, 1, 0.5 ms [deg]
  double first() const { return coarse - middle; }
  double second() const { return middle - fine; }
};

Steps yaw_at_three_steps(FrictionNormal mode) {
  return {yaw_after_push(mode, 0.002), yaw_after_push(mode, 0.001), yaw_after_push(mode, 0.0005)};
}

// The bounds from the contact law and from the previous step's solution converge at first
// order: halving the step halves the change (measured with contact_law: 36.378 / 36.318 /
// 36.288 deg, changes 0.060 then 0.030 deg), and 2 ms is within 0.15 deg of 0.5 ms.
class FirstOrderUnderThePush : public ::testing::TestWithParam<FrictionNormal> {};

TEST_P(FirstOrderUnderThePush, HalvingTheStepHalvesTheChange) {
  const Steps s = yaw_at_three_steps(GetParam());
  EXPECT_GT(s.first(), 0.0);
  EXPECT_GT(s.second(), 0.35 * s.first());
  EXPECT_LT(s.second(), 0.65 * s.first());
  EXPECT_LT(std::abs(s.coarse - s.fine), 0.15);
}

std::string mode_name(const ::testing::TestParamInfo<FrictionNormal>& i) {
  return to_string(i.param);
}

INSTANTIATE_TEST_SUITE_P(FrictionNormal, FirstOrderUnderThePush,
                         ::testing::Values(FrictionNormal::contact_law,
                                           FrictionNormal::previous_step),
                         mode_name);

// ODE's dContactApprox1 (the default, the shipped physics) does not yet at these steps: the
// changes hardly shrink (measured: 37.572 / 37.121 / 36.742 deg, changes 0.451 then 0.379 deg),
// the symptom of docs/experiments.md. Fails if ODE's bound changes: then re-measure the docs'
// physics_dt figures.
TEST(FrictionNormal, LcpBoundIsNotConvergedAtTheShippedSteps) {
  const Steps s = yaw_at_three_steps(FrictionNormal::lcp);
  EXPECT_GT(s.second(), 0.75 * s.first());
  EXPECT_GT(std::abs(s.coarse - s.fine), 0.5);
}

// The previous step's LCP force is the contact law's value on flat ground (the soft contact's
// force after a step is kp depth - kd v_sep of the step's end): under the push the two bounds
// give the same yaw to 1e-3 deg at 2 and 1 ms (measured: 36.377801 and 36.317537 deg, both).
TEST(FrictionNormal, PreviousStepIsTheContactLawOnFlatGround) {
  for (const double dt : {0.002, 0.001}) {
    const double ps = yaw_after_push(FrictionNormal::previous_step, dt);
    const double law = yaw_after_push(FrictionNormal::contact_law, dt);
    EXPECT_NEAR(ps, law, 1e-3) << "physics_dt " << dt;
  }
}

/// RMS of e1 over every row of faults/gyro_bias_step (lpv, Kalman pitch; no push, a -30 deg
/// descent behind a convex crease) at `physics_dt` with the bound `mode` [m].
double crease_run_rms_e1(FrictionNormal mode, double physics_dt) {
  io::Scenario sc = test::shipped_scenario("faults/gyro_bias_step");
  sc.physics_dt = physics_dt;
  sc.friction_normal = mode;
  ClosedLoopOptions o;
  o.gains = test::shipped_gains(ControllerKind::lpv);
  o.kalman.r = kalman_r_from_accel_noise(sc.imu.accel_noise_std);
  double sum = 0.0;
  std::size_t n = 0;
  for (const TraceRow& r : test::run_rows(sc, o)) {
    sum += r.e1 * r.e1;
    ++n;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

// Where the wheels roll over the convex edge onto the descent, contact_law's damper reads the
// step's normal rotation as separation and the wheels slide: at 2 ms the run is 8.5 % off its
// 0.5 ms value (RMS over every row, measured 4.808 vs 4.431 mm). The previous step's LCP force
// is the constraint's own and holds them, as lcp (converged there) does: 4.389 vs 4.423 mm
// (0.76 %, the start-up's first-order error, the same in every mode; lcp 4.388 vs 4.422 mm).
TEST(FrictionNormal, PreviousStepHoldsTheWheelsOverAConvexEdgeAtTwoMilliseconds) {
  const double coarse = crease_run_rms_e1(FrictionNormal::previous_step, 0.002);
  const double fine = crease_run_rms_e1(FrictionNormal::previous_step, 0.0005);
  EXPECT_NEAR(coarse, fine, 0.01 * fine);
  EXPECT_NEAR(coarse, crease_run_rms_e1(FrictionNormal::lcp, 0.002), 0.001 * coarse);
  const double law_fine = crease_run_rms_e1(FrictionNormal::contact_law, 0.0005);
  EXPECT_GT(crease_run_rms_e1(FrictionNormal::contact_law, 0.002), 1.05 * law_fine);
}

/// faults/low_friction_ramp with the nonlinear controller (it slides down the 0.5-friction
/// descent with its wheels reversed and meets the flat at 1.56 m/s) at `physics_dt` with
/// `iterations` friction re-solves: the run's max |e2| [m] and the steps solved again.
std::pair<double, std::uint64_t> sliding_impact_max_e2(double physics_dt, int iterations) {
  io::Scenario sc = test::shipped_scenario("faults/low_friction_ramp");
  sc.physics_dt = physics_dt;
  sc.friction_iterations = iterations;
  ClosedLoopOptions o;
  o.controller = ControllerKind::nonlinear;
  o.kalman.r = kalman_r_from_accel_noise(sc.imu.accel_noise_std);
  ClosedLoop loop(sc, o);
  double max_e2 = 0.0;
  while (!loop.finished()) max_e2 = std::max(max_e2, std::abs(loop.step().e2));
  return {max_e2, loop.plant().friction_resolves()};
}

// Through the impact the normal force falls by a quarter per 1 ms step, so the last step's N
// is the wrong bound and the wheels grip unequally: max |e2| 47.8 mm at 2 ms, 7.4 mm at 1 ms
// against 1.22 mm at 0.25 ms. Solving those steps again with the forces they solved as the
// bounds (friction_iterations 5: about 1 % of the steps) gives 1.18 mm at 2 ms and 1.20 mm at
// 1 ms.
TEST(FrictionNormal, ResolvingTheBoundsConvergesASlidingImpact) {
  const auto fine = sliding_impact_max_e2(0.00025, 5);
  const auto coarse = sliding_impact_max_e2(0.002, 5);
  const auto lagged = sliding_impact_max_e2(0.002, 0);
  EXPECT_NEAR(coarse.first, fine.first, 0.1 * fine.first);
  EXPECT_GT(lagged.first, 10.0 * fine.first);  // without the re-solves: not converged
  EXPECT_EQ(lagged.second, 0u);
  EXPECT_GT(coarse.second, 0u);
  EXPECT_LT(coarse.second, 12000u / 20);  // a few extra solves (143) for the run's 12000 steps
}

TEST(FrictionNormal, FrictionIterationsAreValidated) {
  PlantConfig c;
  c.friction_iterations = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.friction_iterations = PlantConfig::kMaxFrictionIterations + 1;
  try {
    c.validate();
    FAIL() << "21 iterations accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PlantConfig.friction_iterations"), std::string::npos);
  }
  c.friction_iterations = PlantConfig::kMaxFrictionIterations;
  EXPECT_NO_THROW(c.validate());
}

// Both bounds tend to the same limit: at 0.5 ms they are 0.45 deg apart, at 2 ms 1.2 deg.
TEST(FrictionNormal, BothBoundsApproachTheSameLimit) {
  const double gap_fine = yaw_after_push(FrictionNormal::lcp, 0.0005) -
                          yaw_after_push(FrictionNormal::contact_law, 0.0005);
  const double gap_coarse = yaw_after_push(FrictionNormal::lcp, 0.002) -
                            yaw_after_push(FrictionNormal::contact_law, 0.002);
  EXPECT_GT(gap_fine, 0.0);
  EXPECT_LT(gap_fine, 0.5 * gap_coarse);
}

// The contact-law and previous-step bounds keep the statics of slope_margins(): on 30 deg the
// robot holds with 5 % more friction than required and slides with 5 % less (as
// FrictionThreshold for lcp).
class StaticThreshold : public ::testing::TestWithParam<FrictionNormal> {};

TEST_P(StaticThreshold, HoldsAboveAndSlidesBelowTheRequiredFriction) {
  for (const double psi : {0.0, test::kPi}) {
    const SlopeMargins m = slope_margins(RobotParams{}, deg(30));
    const double mu_req = std::cos(psi) > 0 ? m.mu_required_up : m.mu_required_down;
    for (const double factor : {1.05, 0.95}) {
      RobotParams robot;
      robot.tyre_friction = factor * mu_req;
      PlantConfig cfg;
      cfg.friction_normal = GetParam();
      Plant plant(robot, test::plane_slope(deg(30)), cfg, {0.5, 0.0, psi}, 1);
      plant.step(0.3);
      const Eigen::Vector3d p0 = plant.state().position;
      plant.step(2.0);
      const double moved = (plant.state().position - p0).norm();
      if (factor > 1.0)
        EXPECT_LT(moved, 1e-3) << "psi " << psi << ", mu = " << robot.tyre_friction;
      else
        EXPECT_GT(moved, 0.05) << "psi " << psi << ", mu = " << robot.tyre_friction;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(FrictionNormal, StaticThreshold,
                         ::testing::Values(FrictionNormal::contact_law,
                                           FrictionNormal::previous_step),
                         mode_name);

}  // namespace
}  // namespace sim
}  // namespace lpv_tracker
