// The robot-file ranges of io/file_limits.hpp are "what ODE handles": the default robot with
// any one value at either end of its range (where RobotParams::validate() accepts the
// combination) is built and driven without an ODE assertion, which would abort this test
// binary. A physics blow-up (an exception) is an acceptable outcome; an abort is not.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "lpv_tracker/io/file_limits.hpp"
#include "lpv_tracker/sim/plant.hpp"

namespace lpv_tracker {
namespace sim {
namespace {

namespace lim = io::limits;

struct Knob {
  std::string name;
  lim::Range range;
  std::function<void(RobotParams&, double)> set;
};

std::vector<Knob> knobs() {
  return {
      {"chassis.mass", lim::kChassisMass, [](RobotParams& p, double v) { p.chassis_mass = v; }},
      {"wheels.mass", lim::kWheelMass, [](RobotParams& p, double v) { p.wheel_mass = v; }},
      {"chassis.size[0]", lim::kChassisExtent,
       [](RobotParams& p, double v) { p.chassis_size.x() = v; }},
      {"chassis.size[1]", lim::kChassisExtent,
       [](RobotParams& p, double v) { p.chassis_size.y() = v; }},
      {"wheels.radius", lim::kWheelRadius, [](RobotParams& p, double v) { p.wheel_radius = v; }},
      {"wheels.width", lim::kWheelWidth, [](RobotParams& p, double v) { p.wheel_width = v; }},
      {"wheels.track", lim::kTrack, [](RobotParams& p, double v) { p.track = v; }},
      {"caster.radius", lim::kCasterRadius, [](RobotParams& p, double v) { p.caster_radius = v; }},
      {"caster.position[0]", lim::kBodyOffset,
       [](RobotParams& p, double v) { p.caster_position.x() = v; }},
      {"caster.position[1]", lim::kBodyOffset,
       [](RobotParams& p, double v) { p.caster_position.y() = v; }},
      {"wheels.max_torque", lim::kMaxTorque,
       [](RobotParams& p, double v) { p.wheel_max_torque = v; }},
      {"wheels.max_speed", lim::kMaxWheelSpeed,
       [](RobotParams& p, double v) { p.wheel_max_speed = v; }},
      {"wheels.max_acceleration", lim::kMaxWheelAcceleration,
       [](RobotParams& p, double v) { p.wheel_max_acceleration = v; }},
      {"wheels.friction", lim::kFriction, [](RobotParams& p, double v) { p.tyre_friction = v; }},
      {"caster.friction", lim::kFriction, [](RobotParams& p, double v) { p.caster_friction = v; }},
      {"contact.stiffness", lim::kContactStiffness,
       [](RobotParams& p, double v) { p.contact_stiffness = v; }},
      {"contact.damping", lim::kContactDamping,
       [](RobotParams& p, double v) { p.contact_damping = v; }},
  };
}

TEST(RobotBounds, EveryEndOfEveryRangeIsDrivenWithoutAnOdeAssertion) {
  int driven = 0;
  std::vector<std::string> skipped;
  for (const Knob& k : knobs()) {
    for (const double v : {k.range.lo, k.range.hi}) {
      RobotParams p;
      k.set(p, v);
      try {
        p.validate();
      } catch (const std::invalid_argument&) {
        skipped.push_back(k.name + " = " + std::to_string(v));  // a cross-field rule
        continue;
      }
      PlantConfig c;
      Plant plant(p, Terrain{}, c, {0.0, 0.0, 0.0}, 1);
      plant.set_wheel_speed_targets(5.0, 4.0);
      try {
        for (int i = 0; i < 20; ++i) plant.step(0.05);  // 1 s, 1000 physics steps
      } catch (const PhysicsBlowUp&) {
      }
      ++driven;
    }
  }
  // Of the 34 ends, 6 break a cross-field rule of validate() with the other values at their
  // defaults (the CoM inside the box, the caster ahead of the axle and beyond the CoM, the track
  // wider than two wheels, the caster smaller than two wheel radii) and are skipped.
  EXPECT_EQ(driven, 28);
  for (const std::string& s : skipped) std::printf("skipped (validate()): %s\n", s.c_str());
}

}  // namespace
}  // namespace sim
}  // namespace lpv_tracker
