// Physical checks of the ODE plant with stated tolerances.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/plant.hpp"
#include "sim_test_support.hpp"

namespace lpv_tracker {
namespace sim {
namespace {

using test::deg;

constexpr double kG = 9.81;

/// Slip of the left wheel [m/s]: rolling without slip moves base_link (the chassis point under
/// the axle, on the ground) at r times the hinge rate, whatever the chassis pitch rate.
double slip(const PlantState& s, double r) {
  return s.left.speed * r - s.velocity_body.x();
}

ImuParams noiseless_imu() {
  ImuParams p;
  p.accel_noise_std = 0.0;
  p.gyro_noise_std = 0.0;
  return p;
}

TEST(PlantPhysics, RestingOnLevelGroundImuReadsPlusG) {
  Plant plant(RobotParams{}, Terrain{}, PlantConfig{}, {0.0, 0.0, 0.3}, 1);
  ImuModel imu(noiseless_imu(), plant.config().gravity, 1);
  plant.step(0.5, &imu);  // settle
  while (imu.has_sample()) imu.pop();
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  int n = 0;
  plant.step(1.0, &imu);
  while (imu.has_sample()) {
    const StampedImuSample s = imu.pop();
    f += s.measured.specific_force;
    w += s.measured.angular_rate;
    ++n;
  }
  ASSERT_EQ(n, 100);  // 100 Hz
  f /= n;
  w /= n;
  constexpr double kTolAccel = 0.01;  // [m/s^2]
  EXPECT_NEAR(f.x(), 0.0, kTolAccel);
  EXPECT_NEAR(f.y(), 0.0, kTolAccel);
  EXPECT_NEAR(f.z(), kG, kTolAccel);
  EXPECT_LT(w.norm(), 1e-4);                           // [rad/s]
  EXPECT_NEAR(plant.state().position.z(), 0.0, 1e-3);  // contact compression < 1 mm
  EXPECT_NEAR(plant.state().pitch, 0.0, deg(0.05));
  EXPECT_NEAR(plant.state().yaw, 0.3, 1e-6);
}

// The robot stands on a 30 deg plane, motors holding (zero speed target), facing up (caster
// uphill) or down (caster downhill).
class HoldOnRamp : public ::testing::TestWithParam<double> {};

TEST_P(HoldOnRamp, DoesNotSlideAndImuReadsGSinTheta) {
  const double psi = GetParam();
  const RobotParams robot;
  Plant plant(robot, test::plane_slope(deg(30)), PlantConfig{}, {0.5, 0.0, psi}, 1);
  ImuModel imu(noiseless_imu(), plant.config().gravity, 1);
  plant.step(0.5, &imu);
  const Eigen::Vector3d p0 = plant.state().position;
  while (imu.has_sample()) imu.pop();
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  int n = 0;
  plant.step(5.0, &imu);
  while (imu.has_sample()) {
    f += imu.pop().measured.specific_force;
    ++n;
  }
  f /= n;
  const PlantState& s = plant.state();
  const double expected_pitch = std::cos(psi) > 0 ? deg(30) : -deg(30);
  constexpr double kTolDisplacement = 1e-3;  // [m] over 5 s
  EXPECT_LT((s.position - p0).norm(), kTolDisplacement);
  EXPECT_NEAR(s.pitch, expected_pitch, deg(0.1));  // contact compression tilts it 0.02 deg
  // Specific force of eq. (21)'s convention: a_x = +g sin(theta), a_z = g cos(theta).
  constexpr double kTolAccel = 0.01;  // [m/s^2]
  EXPECT_NEAR(f.x(), kG * std::sin(s.pitch), kTolAccel);
  EXPECT_NEAR(f.x(), kG * std::sin(expected_pitch), 0.02);
  EXPECT_NEAR(f.z(), kG * std::cos(s.pitch), kTolAccel);
  // The motors hold exactly the statics' torque (frictionless caster: wheels carry m g sin).
  const SlopeMargins m = slope_margins(robot, deg(30));
  const double sign = std::cos(psi) > 0 ? 1.0 : -1.0;
  EXPECT_NEAR(s.left.torque + s.right.torque, sign * 2.0 * m.torque_required,
              0.02 * m.torque_required);
  EXPECT_TRUE(s.left.in_contact && s.right.in_contact && s.caster_in_contact);
  EXPECT_FALSE(s.chassis_in_contact);
}

INSTANTIATE_TEST_SUITE_P(FacingUpAndDown, HoldOnRamp, ::testing::Values(0.0, test::kPi));

TEST(PlantPhysics, DefaultRobotHasDocumentedSlopeMargins) {
  const RobotParams robot;
  const SlopeMargins m = slope_margins(robot, deg(30));
  // The numbers documented in config/robots/default.yaml.
  EXPECT_NEAR(m.torque_required, 1.25, 0.01);
  EXPECT_NEAR(m.mu_required_up, 0.613, 0.002);
  EXPECT_NEAR(m.mu_required_down, 0.796, 0.002);
  EXPECT_NEAR(m.tip_angle, deg(41.5), deg(0.1));
  EXPECT_GT(m.mu_required_up, std::tan(deg(30)));  // the caster carries part of the weight
  EXPECT_GT(robot.wheel_max_torque, 2.0 * m.torque_required);
  EXPECT_GT(robot.tyre_friction, 1.2 * m.mu_required);
}

// The statics of slope_margins() predict where the simulated robot starts to slide: it holds
// with 5 % more friction than required and slides with 5 % less, both orientations.
class FrictionThreshold : public ::testing::TestWithParam<double> {};

TEST_P(FrictionThreshold, MatchesStatics) {
  const double psi = GetParam();
  const bool caster_uphill = std::cos(psi) > 0;
  const SlopeMargins m = slope_margins(RobotParams{}, deg(30));
  const double mu_req = caster_uphill ? m.mu_required_up : m.mu_required_down;
  for (const double factor : {1.05, 0.95}) {
    RobotParams robot;
    robot.tyre_friction = factor * mu_req;
    Plant plant(robot, test::plane_slope(deg(30)), PlantConfig{}, {0.5, 0.0, psi}, 1);
    plant.step(0.3);
    const Eigen::Vector3d p0 = plant.state().position;
    plant.step(2.0);
    const double moved = (plant.state().position - p0).norm();
    if (factor > 1.0) {
      EXPECT_LT(moved, 1e-3) << "mu = " << robot.tyre_friction << " should hold";
    } else {
      EXPECT_GT(moved, 0.05) << "mu = " << robot.tyre_friction << " should slide";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(CasterUpAndDownhill, FrictionThreshold, ::testing::Values(0.0, test::kPi));

TEST(PlantPhysics, TorqueLimitBelowStaticsRollsBack) {
  const SlopeMargins m = slope_margins(RobotParams{}, deg(30));
  for (const double factor : {1.1, 0.9}) {
    RobotParams robot;
    robot.wheel_max_torque = factor * m.torque_required;
    Plant plant(robot, test::plane_slope(deg(30)), PlantConfig{}, {0.5, 0.0, 0.0}, 1);
    plant.step(0.3);
    const double x0 = plant.state().position.x();
    plant.step(1.0);
    const double dx = plant.state().position.x() - x0;
    if (factor > 1.0)
      EXPECT_GT(dx, -1e-3);
    else
      EXPECT_LT(dx, -0.05);  // rolls back down
  }
}

TEST(PlantPhysics, CommandedWheelSpeedGivesGroundSpeedOnFlat) {
  const RobotParams robot;
  Plant plant(robot, Terrain{}, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  const double w = 6.0;  // [rad/s] -> 0.45 m/s
  plant.set_wheel_speed_targets(w, w);
  plant.step(1.5);
  const PlantState a = plant.state();
  EXPECT_NEAR(a.left.speed, w, 0.01 * w);
  EXPECT_NEAR(a.right.speed, w, 0.01 * w);
  constexpr double kTolRatio = 0.02;  // 2 % of the commanded ground speed
  EXPECT_NEAR(a.ground_speed, w * robot.wheel_radius, kTolRatio * w * robot.wheel_radius);
  // Over one more second: wheel angle and travelled distance agree (no slip, r_eff = r).
  plant.step(1.0);
  const PlantState b = plant.state();
  EXPECT_NEAR(b.left.angle - a.left.angle, w * 1.0, 0.005 * w);
  EXPECT_NEAR((b.position.x() - a.position.x()) / robot.wheel_radius, b.left.angle - a.left.angle,
              0.005 * w);
  EXPECT_NEAR(b.position.y(), 0.0, 1e-3);
  EXPECT_NEAR(b.yaw, 0.0, deg(0.1));
}

TEST(PlantPhysics, TurnsInPlaceAtKinematicRate) {
  const RobotParams robot;
  Plant plant(robot, Terrain{}, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  const double w = 3.0;
  plant.set_wheel_speed_targets(-w, w);
  plant.step(1.0);
  const double expected = 2.0 * w * robot.wheel_radius / robot.track;  // [rad/s]
  EXPECT_NEAR(plant.state().angular_velocity_body.z(), expected, 0.02 * expected);
  EXPECT_LT(plant.state().position.head<2>().norm(), 5e-3);  // turns about base_link
}

TEST(PlantPhysics, SetpointSlewsAtMaxAcceleration) {
  RobotParams robot;
  robot.wheel_max_acceleration = 20.0;
  Plant plant(robot, Terrain{}, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  plant.set_wheel_speed_targets(100.0, -3.0);  // left clamped to wheel_max_speed
  EXPECT_DOUBLE_EQ(plant.state().left.target, robot.wheel_max_speed);
  plant.step(0.1);
  EXPECT_NEAR(plant.state().left.setpoint, 2.0, 1e-9);
  EXPECT_NEAR(plant.state().right.setpoint, -2.0, 1e-9);
  plant.step(0.1);
  EXPECT_NEAR(plant.state().right.setpoint, -3.0, 1e-9);
  plant.step(1.0);
  EXPECT_NEAR(plant.state().left.setpoint, robot.wheel_max_speed, 1e-9);
}

// Climbs the paper's +30 deg ramp at the paper's speed: along-slope 0.5 m/s = 0.433 / cos30.
TEST(PlantPhysics, ClimbsThirtyDegreeRampAtPaperSpeed) {
  const RobotParams robot;
  Plant plant(robot, test::paper_climb(), PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  const double v = 0.433 / std::cos(deg(30));
  plant.set_wheel_speed_targets(v / robot.wheel_radius, v / robot.wheel_radius);
  int on_ramp = 0;
  bool wheels_in_contact = true;
  int caster_airborne = 0;              // [ms] in total
  int caster_hop = 0, longest_hop = 0;  // [ms]
  double max_speed_err = 0.0, max_ground_err = 0.0, max_pitch_err = 0.0;
  for (int k = 0; k < 9000; ++k) {
    plant.step(0.001);
    const PlantState& s = plant.state();
    wheels_in_contact &= s.left.in_contact && s.right.in_contact;
    caster_airborne += s.caster_in_contact ? 0 : 1;
    caster_hop = s.caster_in_contact ? 0 : caster_hop + 1;
    longest_hop = std::max(longest_hop, caster_hop);
    // Fully on the 30 deg section: wheels at x >= 1.4 + 0.05, caster at x <= 2.4 - 0.05.
    if (s.position.x() > 1.45 && s.position.x() + robot.caster_position.x() < 2.35) {
      ++on_ramp;
      max_speed_err = std::max(max_speed_err, std::abs(s.velocity_body.x() - v));
      max_ground_err = std::max(max_ground_err, std::abs(s.ground_speed - 0.433));
      max_pitch_err = std::max(max_pitch_err, std::abs(s.pitch - deg(30)));
    }
  }
  const PlantState& s = plant.state();
  EXPECT_GT(on_ramp, 50);
  EXPECT_LT(max_speed_err, 0.02 * v);
  EXPECT_LT(max_ground_err, 0.02 * 0.433);
  EXPECT_LT(max_pitch_err, deg(0.2));
  EXPECT_TRUE(wheels_in_contact);
  // The 3 cm ball caster hops over the convex creases at 0.5 m/s (v^2 / r_caster > g) and
  // when the wheels pass the concave 15 -> 30 deg crease; measured: 18, 100 and 37 ms.
  EXPECT_LT(longest_hop, 150);
  EXPECT_LT(caster_airborne, 250);
  EXPECT_EQ(s.chassis_contact_steps, 0u);  // the transitions clear the 0.04 m ground clearance
  EXPECT_GT(s.position.x(), 3.0);          // on the plateau
  EXPECT_NEAR(s.position.z(), test::paper_climb_height(), 2e-3);
  EXPECT_NEAR(s.yaw, 0.0, deg(0.1));
  EXPECT_NEAR(s.position.y(), 0.0, 2e-3);
}

TEST(PlantPhysics, DescendsThirtyDegreeRampWithoutSliding) {
  const RobotParams robot;
  // Plateau first, then down 15/30/15 deg.
  Terrain t = test::strip_terrain(
      -1.0, {{2.0, 0.0, 1.0}, {0.4, -deg(15), 1.0}, {1.0, -deg(30), 1.0}, {0.4, -deg(15), 1.0}});
  t.strips[0].start.z() = test::paper_climb_height();
  Plant plant(robot, t, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  const double v = 0.40 / std::cos(deg(30));
  plant.set_wheel_speed_targets(v / robot.wheel_radius, v / robot.wheel_radius);
  // Slip is measured where wheels and caster stand on one plane, the wheels 2 cm or more from a
  // crease (a sphere wheel touches both planes within r tan(15 deg / 2) = 1 cm of one; there
  // its contact point is not under the axle and base_link's speed is not r times the hinge
  // rate).
  const TerrainMap& map = plant.terrain();
  double max_slip = 0.0;
  int checked = 0;
  for (int k = 0; k < 800; ++k) {
    plant.step(0.01);
    const PlantState& s = plant.state();
    const Eigen::Vector3d caster =
        s.position + s.rotation * Eigen::Vector3d(robot.caster_position.x(), 0, 0);
    const SurfacePoint under_base = map.surface_at(s.position.x(), s.position.y());
    const SurfacePoint under_caster = map.surface_at(caster.x(), caster.y());
    const Eigen::Vector3d ahead = s.position + 0.02 * s.rotation.col(0);
    const Eigen::Vector3d behind = s.position - 0.02 * s.rotation.col(0);
    const bool off_crease = map.surface_at(ahead.x(), ahead.y()).patch == under_base.patch &&
                            map.surface_at(behind.x(), behind.y()).patch == under_base.patch;
    const double slope = under_base.slope_along(s.yaw);
    if (s.time > 0.5 && off_crease && under_base.patch == under_caster.patch &&
        std::abs(s.pitch - slope) < deg(0.5)) {
      max_slip = std::max(max_slip, std::abs(slip(s, robot.wheel_radius)));
      ++checked;
    }
  }
  const PlantState& s = plant.state();
  EXPECT_GT(checked, 300);
  EXPECT_LT(max_slip, 0.02 * v);
  EXPECT_EQ(s.chassis_contact_steps, 0u);
  EXPECT_GT(s.position.x(), 2.9);
  EXPECT_NEAR(s.position.z(), 0.0, 1e-3);
}

TEST(PlantPhysics, LowFrictionGroundPatchMakesWheelsSlip) {
  // A flat patch at ground level replaces the ground plane's friction inside its footprint.
  Terrain ice = test::strip_terrain(-1.0, {{3.0, 0.0, 0.05}}, 2.0);
  for (const bool icy : {false, true}) {
    const RobotParams robot;
    Plant plant(robot, icy ? ice : Terrain{}, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
    plant.set_wheel_speed_targets(10.0, 10.0);  // hard acceleration, 0.75 m/s
    plant.step(0.3);
    const PlantState& s = plant.state();
    const double sl = slip(s, robot.wheel_radius);
    if (icy)
      EXPECT_GT(sl, 0.2);  // mu g = 0.5 m/s^2 cannot follow 3 m/s^2
    else
      EXPECT_LT(std::abs(sl), 0.01);
  }
}

TEST(PlantPhysics, ImpulseChangesMomentumByImpulse) {
  // Zero gravity and frictionless contacts: nothing but the push acts on the robot.
  RobotParams robot;
  robot.tyre_friction = 0.0;
  PlantConfig cfg;
  cfg.gravity.setZero();
  Plant plant(robot, Terrain{}, cfg, {0.0, 0.0, 0.0}, 1);
  plant.step(0.05);
  const Eigen::Vector3d v0 = plant.state().com_velocity;
  Disturbance d;
  d.kind = Disturbance::Kind::impulse;
  d.vector = {3.0, -2.0, 0.0};  // [N s]
  d.point = robot.com();
  plant.apply(d);
  plant.step(0.01);
  const double m = robot.total_mass();
  EXPECT_LT((plant.state().com_velocity - v0 - d.vector / m).norm(), 1e-9);
  // It acted in the first of the period's 10 physics steps: the period's state says so (the
  // trace's push_active, the recovery metric's start), the next period's does not.
  EXPECT_TRUE(plant.state().push_active);
  plant.step(0.01);
  EXPECT_FALSE(plant.state().push_active);

  // A force for a duration that is not a multiple of physics_dt integrates to F T exactly.
  const Eigen::Vector3d v1 = plant.state().com_velocity;
  Disturbance f;
  f.time = plant.time() + 0.0203;
  f.kind = Disturbance::Kind::force;
  f.vector = {0.0, 10.0, 0.0};  // [N]
  f.duration = 0.2505;          // [s]
  f.point = robot.com();
  plant.schedule(f);
  bool seen_active = false;
  for (int k = 0; k < 40; ++k) {
    plant.step(0.01);
    seen_active |= plant.state().push_active;
  }
  EXPECT_TRUE(seen_active);
  EXPECT_FALSE(plant.state().push_active);
  EXPECT_LT((plant.state().com_velocity - v1 - f.vector * f.duration / m).norm(), 1e-9);
}

TEST(PlantPhysics, BodyFramePushFollowsHeading) {
  RobotParams robot;
  robot.tyre_friction = 0.0;
  PlantConfig cfg;
  cfg.gravity.setZero();
  Plant plant(robot, Terrain{}, cfg, {0.0, 0.0, test::kPi / 2}, 1);
  Disturbance d;
  d.kind = Disturbance::Kind::impulse;
  d.frame = Disturbance::Frame::body;
  d.vector = {2.0, 0.0, 0.0};  // forward = world +y here
  d.point = robot.com();
  plant.apply(d);
  plant.step(0.01);
  const Eigen::Vector3d v = plant.state().com_velocity * robot.total_mass();
  EXPECT_NEAR(v.x(), 0.0, 1e-9);
  EXPECT_NEAR(v.y(), 2.0, 1e-9);
}

TEST(PlantPhysics, BlowUpFromAbsurdParametersThrows) {
  RobotParams robot;
  robot.wheel_max_torque = 1e7;
  robot.wheel_max_speed = 1e6;
  robot.wheel_max_acceleration = 1e12;
  Plant plant(robot, Terrain{}, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  plant.set_wheel_speed_targets(1e6, -1e6);
  try {
    plant.step(0.1);
    FAIL() << "no PhysicsBlowUp";
  } catch (const PhysicsBlowUp& e) {
    EXPECT_NE(std::string(e.what()).find("physics blow-up"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("blowup_angular_rate"), std::string::npos) << e.what();
  }
  EXPECT_THROW(plant.step(0.01), PhysicsBlowUp);  // stays dead
}

TEST(PlantPhysics, NonFiniteStateThrows) {
  PlantConfig cfg;
  cfg.gravity = {0.0, 0.0, -1e306};  // overflows to inf / NaN within a few steps
  cfg.blowup_speed = 1e308;
  cfg.blowup_angular_rate = 1e308;
  Plant plant(RobotParams{}, Terrain{}, cfg, {0.0, 0.0, 0.0}, 1);
  try {
    plant.step(0.5);
    FAIL() << "no PhysicsBlowUp";
  } catch (const PhysicsBlowUp& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.find("non-finite") != std::string::npos ||
                what.find(" inf ") != std::string::npos || what.find("nan") != std::string::npos)
        << what;
    EXPECT_NE(what.find("physics blow-up at t = "), std::string::npos) << what;
  }
}

/// Records the states an observer is given, one pair per physics step.
class RecordingObserver final : public PhysicsStepObserver {
 public:
  std::vector<PlantState> before, after;
  void on_physics_step(const PlantState& b, const PlantState& a, double) noexcept override {
    before.push_back(b);
    after.push_back(a);
  }
};

TEST(PlantPhysics, ObserverGetsEachStepsStatesAndChangesNothing) {
  const RobotParams robot;
  Plant watched(robot, test::paper_climb(), PlantConfig{}, {0.0, 0.0, 0.0}, 7);
  Plant plain(robot, test::paper_climb(), PlantConfig{}, {0.0, 0.0, 0.0}, 7);
  const PlantState start = watched.state();
  RecordingObserver obs;
  for (Plant* p : {&watched, &plain}) p->set_wheel_speed_targets(4.0, 3.0);
  watched.step(0.01, &obs);
  plain.step(0.01);
  ASSERT_EQ(obs.after.size(), 10u);
  EXPECT_EQ(obs.before[0].time, start.time);
  EXPECT_EQ(obs.before[0].position, start.position);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_DOUBLE_EQ(obs.after[k].time, 0.001 * double(k + 1)) << k;
    if (k > 0) {  // each step starts where the last one ended
      EXPECT_EQ(obs.before[k].time, obs.after[k - 1].time) << k;
      EXPECT_EQ(obs.before[k].position, obs.after[k - 1].position) << k;
      EXPECT_EQ(obs.before[k].velocity_world, obs.after[k - 1].velocity_world) << k;
      EXPECT_EQ(obs.before[k].left.speed, obs.after[k - 1].left.speed) << k;
    }
  }
  EXPECT_NE(obs.after[9].left.angle, start.left.angle);  // the wheels turned
  // The plant's state is the last step's, bit for bit the one of the unobserved twin.
  const PlantState* const last[] = {&obs.after[9], &watched.state()};
  for (const PlantState* s : last) {
    EXPECT_EQ(s->time, plain.state().time);
    EXPECT_EQ(s->position, plain.state().position);
    EXPECT_EQ(s->rotation, plain.state().rotation);
    EXPECT_EQ(s->yaw, plain.state().yaw);
    EXPECT_EQ(s->left.angle, plain.state().left.angle);
    EXPECT_EQ(s->right.torque, plain.state().right.torque);
    EXPECT_EQ(s->left.target, 4.0);
  }
}

TEST(PlantPhysics, BlowUpIsCaughtOnTheStepItHappens) {
  PlantConfig cfg;
  cfg.gravity = {0.0, 0.0, -1e306};  // the speed passes 1e308 (or inf) within a few steps
  cfg.blowup_speed = 1e308;
  cfg.blowup_angular_rate = 1e308;
  Plant plant(RobotParams{}, Terrain{}, cfg, {0.0, 0.0, 0.0}, 1);
  for (int k = 1; k <= 1000; ++k) {
    const PlantState last = plant.state();
    try {
      plant.step(0.001);
    } catch (const PhysicsBlowUp& e) {
      // the message names this step, and the state is still the last sane one
      EXPECT_NE(std::string(e.what()).find("(physics step " + std::to_string(k) + ")"),
                std::string::npos)
          << e.what();
      EXPECT_EQ(plant.physics_steps(), std::uint64_t(k));
      EXPECT_TRUE(plant.state().position.allFinite());
      EXPECT_EQ(plant.state().time, last.time);
      return;
    }
    ASSERT_TRUE(plant.state().velocity_world.allFinite()) << "step " << k << " let it through";
    ASSERT_LE(plant.state().velocity_world.norm(), cfg.blowup_speed) << "step " << k;
  }
  FAIL() << "no PhysicsBlowUp in 1000 steps";
}

TEST(PlantPhysics, RejectsBadInput) {
  Plant plant(RobotParams{}, Terrain{}, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
  EXPECT_THROW(plant.step(0.0105), std::invalid_argument);  // not a multiple of 1 ms
  EXPECT_THROW(plant.step(-0.01), std::invalid_argument);
  EXPECT_THROW(plant.set_wheel_speed_targets(NAN, 0.0), std::invalid_argument);
  EXPECT_THROW(plant.set_wheel_speed_targets(0.0, INFINITY), std::invalid_argument);
  plant.step(0.1);
  Disturbance past;
  past.time = 0.05;
  EXPECT_THROW(plant.schedule(past), std::invalid_argument);
  Disturbance nan_force;
  nan_force.time = 1.0;
  nan_force.vector = {NAN, 0.0, 0.0};
  EXPECT_THROW(plant.schedule(nan_force), std::invalid_argument);
  RobotParams bad;
  bad.wheel_radius = -0.1;
  try {
    Plant p(bad, Terrain{}, PlantConfig{}, {0.0, 0.0, 0.0}, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("RobotParams.wheel_radius"), std::string::npos);
  }
  PlantConfig bad_cfg;
  bad_cfg.physics_dt = 0.0;
  EXPECT_THROW(Plant(RobotParams{}, Terrain{}, bad_cfg, {0.0, 0.0, 0.0}, 1), std::invalid_argument);
  EXPECT_THROW(Plant(RobotParams{}, Terrain{}, PlantConfig{}, {NAN, 0.0, 0.0}, 1),
               std::invalid_argument);
}

TEST(PlantPhysics, QuickStepSolverAlsoClimbs) {
  const RobotParams robot;
  PlantConfig cfg;
  cfg.solver = PlantConfig::Solver::quickstep;
  Plant plant(robot, test::paper_climb(), cfg, {0.0, 0.0, 0.0}, 1);
  const double v = 0.5;
  plant.set_wheel_speed_targets(v / robot.wheel_radius, v / robot.wheel_radius);
  plant.step(9.0);
  EXPECT_NEAR(plant.state().position.z(), test::paper_climb_height(), 3e-3);
  EXPECT_GT(plant.state().position.x(), 3.0);
}

}  // namespace
}  // namespace sim
}  // namespace lpv_tracker
