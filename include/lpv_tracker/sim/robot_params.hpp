// Parameters of the simulated differential-drive robot (filled from a robot YAML file) and the
// static slope analysis that documents its climbing margins. Plain data, Eigen + std only.
//
// Frame: base_link (FLU) has its origin on the ground, under the midpoint of the wheel axle;
// the wheel centres are at (0, +-track/2, wheel_radius).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lpv_tracker {
namespace sim {

struct RobotParams {
  std::string name = "default";

  // Chassis: a box; its mass sits at chassis_com (a bottom-heavy deck: battery on the floor).
  double chassis_mass = 6.0;                            ///< [kg]
  Eigen::Vector3d chassis_size = {0.42, 0.18, 0.07};    ///< box length, width, height [m]
  Eigen::Vector3d chassis_center = {0.15, 0.0, 0.075};  ///< box centre in base_link [m]
  Eigen::Vector3d chassis_com = {0.0623, 0.0, 0.0603};  ///< chassis CoM in base_link [m]

  // Driven wheels (velocity motors with a torque limit).
  double wheel_radius = 0.075;    ///< [m]
  double wheel_width = 0.03;      ///< [m], used for the wheel inertia only
  double wheel_mass = 0.4;        ///< each [kg]
  double track = 0.34;            ///< wheel separation, centre to centre [m]
  double wheel_max_torque = 3.0;  ///< motor torque limit, each wheel [N m]
  double wheel_max_speed = 15.0;  ///< speed targets are clamped to +-this [rad/s]
  /// The motor driver slews its speed setpoint towards the target at most this fast
  /// [rad/s^2] (a speed ramp, as common motor drivers have; 40 rad/s^2 = 3 m/s^2 here).
  double wheel_max_acceleration = 40.0;
  /// Coulomb coefficient of the tyre (a contact uses min(tyre, surface)).
  double tyre_friction = 1.0;

  // Passive ball caster, rigidly on the chassis.
  double caster_radius = 0.03;                    ///< [m]
  Eigen::Vector2d caster_position = {0.33, 0.0};  ///< caster contact point (x, y) in base_link [m]
  double caster_friction = 0.0;                   ///< Coulomb coefficient (0 = ideal swivel/ball)

  // Contact compliance of every robot-terrain contact (tyre / caster / chassis).
  double contact_stiffness = 2.0e5;  ///< [N/m]
  double contact_damping = 1.0e3;    ///< [N s/m]

  /// Total mass [kg].
  double total_mass() const noexcept { return chassis_mass + 2.0 * wheel_mass; }

  /// Whole-robot centre of mass in base_link [m].
  Eigen::Vector3d com() const noexcept {
    return (chassis_mass * chassis_com +
            2.0 * wheel_mass * Eigen::Vector3d(0.0, 0.0, wheel_radius)) /
           total_mass();
  }

  /// Throws std::invalid_argument naming the bad field.
  void validate() const {
    auto bad = [](const std::string& field, const std::string& why) {
      throw std::invalid_argument("RobotParams." + field + ": " + why);
    };
    auto positive = [&](double v, const char* field, const char* unit) {
      if (!std::isfinite(v) || v <= 0.0) bad(field, std::string("must be finite and > 0 ") + unit);
    };
    auto non_negative = [&](double v, const char* field) {
      if (!std::isfinite(v) || v < 0.0) bad(field, "must be finite and >= 0");
    };
    positive(chassis_mass, "chassis_mass", "[kg]");
    for (int i = 0; i < 3; ++i) {
      positive(chassis_size[i], "chassis_size", "[m]");
      if (!std::isfinite(chassis_center[i])) bad("chassis_center", "must be finite [m]");
      if (!std::isfinite(chassis_com[i])) bad("chassis_com", "must be finite [m]");
    }
    positive(wheel_radius, "wheel_radius", "[m]");
    positive(wheel_width, "wheel_width", "[m]");
    positive(wheel_mass, "wheel_mass", "[kg]");
    positive(track, "track", "[m]");
    positive(wheel_max_torque, "wheel_max_torque", "[N m]");
    positive(wheel_max_speed, "wheel_max_speed", "[rad/s]");
    positive(wheel_max_acceleration, "wheel_max_acceleration", "[rad/s^2]");
    non_negative(tyre_friction, "tyre_friction");
    positive(caster_radius, "caster_radius", "[m]");
    if (!std::isfinite(caster_position.x()) || !std::isfinite(caster_position.y()))
      bad("caster_position", "must be finite [m]");
    if (std::abs(caster_position.x()) < caster_radius)
      bad("caster_position", "caster must sit ahead of or behind the axle (|x| >= caster_radius)");
    non_negative(caster_friction, "caster_friction");
    positive(contact_stiffness, "contact_stiffness", "[N/m]");
    positive(contact_damping, "contact_damping", "[N s/m]");
    if (track <= 2.0 * wheel_width) bad("track", "must exceed twice the wheel width");
    const double bottom = chassis_center.z() - 0.5 * chassis_size.z();
    if (bottom <= 0.0)
      bad("chassis_center", "chassis box must clear the ground (z - height/2 > 0)");
    if (caster_radius >= wheel_radius * 2.0) bad("caster_radius", "must be < 2 * wheel_radius");
    if (((chassis_com - chassis_center).array().abs() > 0.5 * chassis_size.array()).any())
      bad("chassis_com", "must lie inside the chassis box");
    // Static stability on level ground: the CoM must lie between axle and caster.
    const double d = com().x();
    if (d * caster_position.x() <= 0.0 || std::abs(d) >= std::abs(caster_position.x()))
      bad("chassis_com", "the robot CoM must lie between the axle and the caster (x)");
  }
};

/// Quasi-static analysis of the robot standing (or driving at constant speed) straight up or
/// down a plane of inclination `slope` [rad]. The caster is frictionless, so the wheels carry
/// the whole along-slope gravity component m g sin(slope); the normal load splits between the
/// wheel line (x = 0) and the caster (x = c) from the moment balance about the wheel contact:
///   N_c = m g (d cos(a) -+ h sin(a)) / c    (- : caster uphill, + : caster downhill),
///   N_w = m g cos(a) - N_c,  mu_required = m g sin(a) / N_w,  torque per wheel = m g sin(a) r / 2
/// with (d, h) the robot CoM in base_link. Tipping over the wheel axle happens when N_c < 0.
struct SlopeMargins {
  double slope = 0.0;             ///< [rad]
  double caster_load_up = 0.0;    ///< caster normal force, caster on the uphill side [N]
  double caster_load_down = 0.0;  ///< caster normal force, caster on the downhill side [N]
  double mu_required = 0.0;       ///< worst of the two directions [-]
  double mu_required_up = 0.0;    ///< caster uphill [-]
  double mu_required_down = 0.0;  ///< caster downhill [-]
  double torque_required = 0.0;   ///< per wheel, to hold or climb at constant speed [N m]
  double tip_angle = 0.0;         ///< slope [rad] at which the robot tips onto its axle side
};

/// Statics of SlopeMargins for slope [rad] and gravity [m/s^2] > 0.
inline SlopeMargins slope_margins(const RobotParams& robot, double slope, double gravity = 9.81) {
  const double m = robot.total_mass();
  const Eigen::Vector3d com = robot.com();
  const double c = std::abs(robot.caster_position.x());
  const double d = std::abs(com.x());  // CoM lies on the caster side of the axle (validate())
  const double h = com.z();
  const double a = std::abs(slope);
  SlopeMargins out;
  out.slope = slope;
  out.caster_load_up = m * gravity * (d * std::cos(a) - h * std::sin(a)) / c;
  out.caster_load_down = m * gravity * (d * std::cos(a) + h * std::sin(a)) / c;
  const double wheel_up = m * gravity * std::cos(a) - out.caster_load_up;
  const double wheel_down = m * gravity * std::cos(a) - out.caster_load_down;
  const double drive = m * gravity * std::sin(a);
  out.mu_required_up = drive / wheel_up;
  out.mu_required_down = wheel_down > 0.0 ? drive / wheel_down : INFINITY;
  out.mu_required = std::max(out.mu_required_up, out.mu_required_down);
  out.torque_required = 0.5 * drive * robot.wheel_radius;
  out.tip_angle = std::atan2(d, h);
  return out;
}

}  // namespace sim
}  // namespace lpv_tracker
