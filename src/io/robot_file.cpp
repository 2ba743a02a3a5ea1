// Strict loader of robot files (see robot_file.hpp and config/robots/default.yaml).
#include "lpv_tracker/io/robot_file.hpp"

#include <map>

#include "strict_yaml_reader.hpp"

namespace lpv_tracker {
namespace io {
namespace {

// RobotParams field -> YAML key, for validate() messages.
const std::map<std::string, std::string>& field_to_key() {
  static const std::map<std::string, std::string> m = {
      {"name", "name"},
      {"chassis_mass", "chassis.mass"},
      {"chassis_size", "chassis.size"},
      {"chassis_center", "chassis.center"},
      {"chassis_com", "chassis.com"},
      {"wheel_radius", "wheels.radius"},
      {"wheel_width", "wheels.width"},
      {"wheel_mass", "wheels.mass"},
      {"track", "wheels.track"},
      {"wheel_max_torque", "wheels.max_torque"},
      {"wheel_max_speed", "wheels.max_speed"},
      {"wheel_max_acceleration", "wheels.max_acceleration"},
      {"tyre_friction", "wheels.friction"},
      {"caster_radius", "caster.radius"},
      {"caster_position", "caster.position"},
      {"caster_friction", "caster.friction"},
      {"contact_stiffness", "contact.stiffness"},
      {"contact_damping", "contact.damping"},
  };
  return m;
}

}  // namespace

sim::RobotParams load_robot_file(const std::string& path) {
  const detail::StrictReader rd(path);
  const YAML::Node root = rd.load_root();
  rd.check_keys(root, "", {"name", "chassis", "wheels", "caster", "contact"});
  sim::RobotParams p;
  p.name = rd.string(root["name"], "name");

  // Ranges: io/file_limits.hpp, "what ODE handles" (chosen by experiment, with margin).
  const std::string ode = "what ODE handles";
  const YAML::Node ch = root["chassis"];
  rd.check_keys(ch, "chassis", {"mass", "size", "center", "com"});
  p.chassis_mass = rd.in_range(ch["mass"], "chassis.mass", limits::kChassisMass, ode);
  p.chassis_size = rd.vector_in_range<3>(ch["size"], "chassis.size", limits::kChassisExtent, ode);
  p.chassis_center =
      rd.vector_in_range<3>(ch["center"], "chassis.center", limits::kBodyOffset, ode);
  p.chassis_com = rd.vector_in_range<3>(ch["com"], "chassis.com", limits::kBodyOffset, ode);

  const YAML::Node w = root["wheels"];
  rd.check_keys(w, "wheels",
                {"radius", "width", "mass", "track", "max_torque", "max_speed", "max_acceleration",
                 "friction"});
  p.wheel_radius = rd.in_range(w["radius"], "wheels.radius", limits::kWheelRadius, ode);
  p.wheel_width = rd.in_range(w["width"], "wheels.width", limits::kWheelWidth, ode);
  p.wheel_mass = rd.in_range(w["mass"], "wheels.mass", limits::kWheelMass, ode);
  p.track = rd.in_range(w["track"], "wheels.track", limits::kTrack, ode);
  p.wheel_max_torque = rd.in_range(w["max_torque"], "wheels.max_torque", limits::kMaxTorque);
  p.wheel_max_speed = rd.in_range(w["max_speed"], "wheels.max_speed", limits::kMaxWheelSpeed);
  p.wheel_max_acceleration =
      rd.in_range(w["max_acceleration"], "wheels.max_acceleration", limits::kMaxWheelAcceleration);
  p.tyre_friction = rd.in_range(w["friction"], "wheels.friction", limits::kFriction);

  const YAML::Node c = root["caster"];
  rd.check_keys(c, "caster", {"radius", "position", "friction"});
  p.caster_radius = rd.in_range(c["radius"], "caster.radius", limits::kCasterRadius, ode);
  p.caster_position =
      rd.vector_in_range<2>(c["position"], "caster.position", limits::kBodyOffset, ode);
  p.caster_friction = rd.in_range(c["friction"], "caster.friction", limits::kFriction);

  const YAML::Node k = root["contact"];
  rd.check_keys(k, "contact", {"stiffness", "damping"});
  p.contact_stiffness =
      rd.in_range(k["stiffness"], "contact.stiffness", limits::kContactStiffness, ode);
  p.contact_damping = rd.in_range(k["damping"], "contact.damping", limits::kContactDamping, ode);

  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    const auto [field, why] = detail::split_validate_message(e.what(), "RobotParams.");
    const auto it = field_to_key().find(field);
    rd.fail(it == field_to_key().end() ? field : it->second, why);
  }
  return p;
}

}  // namespace io
}  // namespace lpv_tracker
