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

  const YAML::Node ch = root["chassis"];
  rd.check_keys(ch, "chassis", {"mass", "size", "center", "com"});
  p.chassis_mass = rd.positive(ch["mass"], "chassis.mass");
  p.chassis_size = rd.vector<3>(ch["size"], "chassis.size");
  p.chassis_center = rd.vector<3>(ch["center"], "chassis.center");
  p.chassis_com = rd.vector<3>(ch["com"], "chassis.com");

  const YAML::Node w = root["wheels"];
  rd.check_keys(w, "wheels",
                {"radius", "width", "mass", "track", "max_torque", "max_speed", "max_acceleration",
                 "friction"});
  p.wheel_radius = rd.positive(w["radius"], "wheels.radius");
  p.wheel_width = rd.positive(w["width"], "wheels.width");
  p.wheel_mass = rd.positive(w["mass"], "wheels.mass");
  p.track = rd.positive(w["track"], "wheels.track");
  p.wheel_max_torque = rd.positive(w["max_torque"], "wheels.max_torque");
  p.wheel_max_speed = rd.positive(w["max_speed"], "wheels.max_speed");
  p.wheel_max_acceleration = rd.positive(w["max_acceleration"], "wheels.max_acceleration");
  p.tyre_friction = rd.non_negative(w["friction"], "wheels.friction");

  const YAML::Node c = root["caster"];
  rd.check_keys(c, "caster", {"radius", "position", "friction"});
  p.caster_radius = rd.positive(c["radius"], "caster.radius");
  p.caster_position = rd.vector<2>(c["position"], "caster.position");
  p.caster_friction = rd.non_negative(c["friction"], "caster.friction");

  const YAML::Node k = root["contact"];
  rd.check_keys(k, "contact", {"stiffness", "damping"});
  p.contact_stiffness = rd.positive(k["stiffness"], "contact.stiffness");
  p.contact_damping = rd.positive(k["damping"], "contact.damping");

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
