// Strict loader of scenario files (see scenario_file.hpp and config/scenarios/paper_ramps.yaml).
#include "lpv_tracker/io/scenario_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "lpv_tracker/angles.hpp"
#include "height_grid_file.hpp"
#include "lpv_tracker/io/robot_file.hpp"
#include "reference_section.hpp"
#include "strict_yaml_reader.hpp"

namespace lpv_tracker {
namespace io {
namespace {

namespace fs = std::filesystem;

double deg(double d) {
  return deg_to_rad(d);
}

/// True when t / dt is a whole number (dt > 0).
bool whole_multiple(double t, double dt) {
  const double r = t / dt;
  return std::abs(r - std::round(r)) <= 1e-6 * std::max(1.0, std::round(r)) && std::round(r) >= 1.0;
}

/// Terrain::validate() with its fields named as the file's keys.
void validate_terrain(const detail::StrictReader& rd, const sim::Terrain& t) {
  try {
    t.validate();
  } catch (const std::invalid_argument& e) {
    // (named pair members, not a structured binding: C++17 lambdas cannot capture those)
    std::pair<std::string, std::string> split =
        detail::split_validate_message(e.what(), "Terrain.");
    std::string& field = split.first;
    const std::string& why = split.second;
    const auto ends = [&field](const char* tail) {
      const std::string s(tail);
      return field.size() >= s.size() && field.compare(field.size() - s.size(), s.size(), s) == 0;
    };
    if (ends(".slope") || ends(".heading") || ends(".max_slope")) field += "_deg";
    rd.fail("terrain." + field, why);
  }
}

/// terrain.heightfield.heights: a list of rows (first row at origin.y), each a list of numbers.
detail::HeightGrid read_inline_heights(const detail::StrictReader& rd, const YAML::Node& n,
                                       const std::string& key) {
  rd.expect_sequence(n, key);
  rd.max_entries(n, key, static_cast<double>(detail::kMaxHeightGridSamples));
  detail::HeightGrid g;
  g.rows = n.size();
  for (std::size_t r = 0; r < n.size(); ++r) {
    const std::string k = detail::index_key(key, r);
    rd.expect_sequence(n[r], k);
    if (r == 0) g.cols = n[r].size();
    if (n[r].size() != g.cols)
      rd.fail(n[r], k, std::to_string(n[r].size()) + " values, row 0 has " +
                           std::to_string(g.cols));
    if (g.values.size() + g.cols > detail::kMaxHeightGridSamples)
      rd.fail(n[r], k, "more than the " + std::to_string(detail::kMaxHeightGridSamples) +
                           " samples allowed");
    for (std::size_t c = 0; c < g.cols; ++c)
      g.values.push_back(rd.number(n[r][c], detail::index_key(k, c)));
  }
  if (g.rows < 2 || g.cols < 2) rd.fail(n, key, "needs at least 2 rows and 2 columns");
  return g;
}

/// terrain.heightfield.file: a CSV or PGM grid next to the scenario (a relative path is taken
/// from the scenario file's folder), read with bounded work.
detail::HeightGrid read_grid_file(const detail::StrictReader& rd, const YAML::Node& n,
                                  const std::string& key, bool& is_pgm) {
  const std::string rel = rd.string(n, key);
  fs::path path(rel);
  if (path.is_relative()) path = fs::path(rd.file()).parent_path() / path;
  const std::string file = path.lexically_normal().string();
  const std::string ext = path.extension().string();
  is_pgm = ext == ".pgm";
  if (!is_pgm && ext != ".csv")
    rd.fail(n, key, "'" + rel + "': must end in .csv or .pgm");
  try {
    const std::string bytes = read_bounded_file(file, kMaxTerrainFileBytes);
    return is_pgm ? detail::parse_height_grid_pgm(bytes) : detail::parse_height_grid_csv(bytes);
  } catch (const FileRefused& e) {
    rd.fail(n, key, "terrain file " + file + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    rd.fail(n, key, "terrain file " + file + ": " + e.what());
  }
}

sim::TerrainHeightfield read_heightfield(const detail::StrictReader& rd, const YAML::Node& n,
                                         double ground_friction) {
  const std::string p = "terrain.heightfield";
  rd.check_keys(n, p, {"origin", "cell", "max_slope_deg"},
                {"heights", "file", "height_scale", "friction"});
  using detail::StrictReader;
  sim::TerrainHeightfield h;
  h.origin = rd.vector_in_range<2>(n["origin"], p + ".origin", limits::kPosition);
  h.cell = rd.in_range(n["cell"], p + ".cell", limits::kHeightfieldCell);
  h.max_slope = deg(rd.in_range(n["max_slope_deg"], p + ".max_slope_deg", limits::kMaxSlopeDeg));
  h.friction = StrictReader::has(n, "friction")
                   ? rd.in_range(n["friction"], p + ".friction", limits::kFriction)
                   : ground_friction;
  if (StrictReader::has(n, "heights") == StrictReader::has(n, "file"))
    rd.fail(n, p, "give exactly one of 'heights' (rows of numbers [m]) or 'file' (.csv or .pgm)");
  bool is_pgm = false;
  const std::string where = StrictReader::has(n, "heights") ? p + ".heights" : p + ".file";
  const detail::HeightGrid g = StrictReader::has(n, "heights")
                                   ? read_inline_heights(rd, n["heights"], where)
                                   : read_grid_file(rd, n["file"], where, is_pgm);
  double scale = 1.0;
  if (StrictReader::has(n, "height_scale"))
    scale = rd.in_range(n["height_scale"], p + ".height_scale", limits::kHeightScale);
  else if (is_pgm)
    rd.fail(n, p + ".height_scale", "required with a .pgm file (metres per grey level)");
  h.rows = g.rows;
  h.cols = g.cols;
  h.heights.resize(g.values.size());
  for (std::size_t i = 0; i < g.values.size(); ++i) {
    h.heights[i] = g.values[i] * scale;
    if (!(h.heights[i] >= limits::kTerrainHeight.lo && h.heights[i] <= limits::kTerrainHeight.hi))
      rd.fail(n[StrictReader::has(n, "heights") ? "heights" : "file"], where,
              "row " + std::to_string(i / g.cols) + ", column " + std::to_string(i % g.cols) +
                  ": height " + std::to_string(h.heights[i]) + " m " +
                  detail::StrictReader::range_message(limits::kTerrainHeight,
                                                      "the ground plane is z = 0"));
  }
  try {
    h.validate("H");
  } catch (const std::invalid_argument& e) {
    const auto [field, why] = detail::split_validate_message(e.what(), "H.");
    rd.fail(field == "heights" ? where : p + "." + (field == "max_slope" ? "max_slope_deg" : field),
            why);
  }
  return h;
}

sim::Terrain read_terrain(const detail::StrictReader& rd, const YAML::Node& n) {
  rd.check_keys(n, "terrain", {"ground_friction"}, {"strips", "heightfield"});
  sim::Terrain t;
  t.ground_friction = rd.in_range(n["ground_friction"], "terrain.ground_friction", limits::kFriction);
  if (detail::StrictReader::has(n, "heightfield"))
    t.heightfield = read_heightfield(rd, n["heightfield"], t.ground_friction);
  if (!detail::StrictReader::has(n, "strips")) {
    validate_terrain(rd, t);
    return t;
  }
  const YAML::Node strips = n["strips"];
  rd.expect_sequence(strips, "terrain.strips");
  rd.max_entries(strips, "terrain.strips", limits::kMaxStrips);
  std::size_t sections = 0;  // of all strips: each is an ODE box collided every physics step
  for (std::size_t i = 0; i < strips.size(); ++i) {
    const std::string p = detail::index_key("terrain.strips", i);
    const YAML::Node s = strips[i];
    rd.check_keys(s, p, {"start", "heading_deg", "width", "sections"}, {"friction"});
    sim::TerrainStrip strip;
    strip.start = rd.vector_in_range<3>(s["start"], p + ".start", limits::kPosition);
    strip.heading = deg(rd.in_range(s["heading_deg"], p + ".heading_deg", limits::kArcAngleDeg));
    strip.width = rd.in_range(s["width"], p + ".width", limits::kStripWidth);
    const double strip_mu = detail::StrictReader::has(s, "friction")
                                ? rd.in_range(s["friction"], p + ".friction", limits::kFriction)
                                : t.ground_friction;
    const YAML::Node secs = s["sections"];
    rd.expect_sequence(secs, p + ".sections");
    if (secs.size() == 0) rd.fail(secs, p + ".sections", "must hold at least one section");
    sections += secs.size();
    if (static_cast<double>(sections) > limits::kMaxSections)
      rd.fail(secs, p + ".sections",
              "at most " + detail::StrictReader::format_bound(limits::kMaxSections) +
                  " sections in all strips together");
    for (std::size_t k = 0; k < secs.size(); ++k) {
      const std::string q = detail::index_key(p + ".sections", k);
      const YAML::Node c = secs[k];
      rd.check_keys(c, q, {"length", "slope_deg"}, {"friction"});
      sim::TerrainSection sec;
      sec.length = rd.in_range(c["length"], q + ".length", limits::kSectionLength);
      sec.slope = deg(rd.number(c["slope_deg"], q + ".slope_deg"));
      sec.friction = detail::StrictReader::has(c, "friction")
                         ? rd.in_range(c["friction"], q + ".friction", limits::kFriction)
                         : strip_mu;
      strip.sections.push_back(sec);
    }
    t.strips.push_back(strip);
  }
  validate_terrain(rd, t);
  return t;
}

Pose2<double> read_pose(const detail::StrictReader& rd, const YAML::Node& n, const std::string& p,
                        const limits::Range& position) {
  rd.check_keys(n, p, {"x", "y", "psi_deg"});
  return {rd.in_range(n["x"], p + ".x", position), rd.in_range(n["y"], p + ".y", position),
          deg(rd.in_range(n["psi_deg"], p + ".psi_deg", limits::kArcAngleDeg))};
}

ReferenceTrajectoryConfig<double> read_reference(const detail::StrictReader& rd,
                                                 const YAML::Node& n) {
  rd.check_keys(n, "reference", {"start", "speed_transition_time", "segments"},
                {"start_stop_time"});
  ReferenceTrajectoryConfig<double> r;
  r.start = read_pose(rd, n["start"], "reference.start", limits::kPosition);
  r.speed_transition_time = rd.in_range(n["speed_transition_time"],
                                        "reference.speed_transition_time", limits::kSpeedTransition);
  if (detail::StrictReader::has(n, "start_stop_time"))  // optional: 0 = the paper's steps
    r.start_stop_time =
        rd.in_range(n["start_stop_time"], "reference.start_stop_time", limits::kSpeedTransition);
  const YAML::Node segs = n["segments"];
  rd.expect_sequence(segs, "reference.segments");
  rd.max_entries(segs, "reference.segments", limits::kMaxSegments);
  if (segs.size() == 0) rd.fail(segs, "reference.segments", "must hold at least one segment");
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string p = detail::index_key("reference.segments", i);
    const YAML::Node s = segs[i];
    rd.expect_map(s, p);
    if (!detail::StrictReader::has(s, "type")) rd.fail(s, p + ".type", "missing required key");
    const std::string type = rd.string(s["type"], p + ".type");
    if (type == "line") {
      rd.check_keys(s, p, {"type", "length", "v_r0"});
      r.segments.push_back(
          Segment<double>::line(rd.in_range(s["length"], p + ".length", limits::kSegmentLength),
                                rd.in_range(s["v_r0"], p + ".v_r0", limits::kSpeed)));
    } else if (type == "arc") {
      rd.check_keys(s, p, {"type", "radius", "angle_deg", "v_r0"});
      const double angle = rd.in_range(s["angle_deg"], p + ".angle_deg", limits::kArcAngleDeg);
      if (angle == 0.0) rd.fail(s["angle_deg"], p + ".angle_deg", "must be non-zero (+ = left)");
      r.segments.push_back(
          Segment<double>::arc(rd.in_range(s["radius"], p + ".radius", limits::kArcRadius),
                               deg(angle), rd.in_range(s["v_r0"], p + ".v_r0", limits::kSpeed)));
    } else {
      rd.fail(s["type"], p + ".type", "must be 'line' or 'arc', got '" + type + "'");
    }
  }
  try {
    const ReferenceTrajectory<double> check(r);  // validates and checks the speed ramps fit
    (void)check;
  } catch (const std::invalid_argument& e) {
    auto [field, why] = detail::split_validate_message(e.what(), "ReferenceTrajectoryConfig.");
    if (field.size() >= 5 && field.compare(field.size() - 5, 5, ".turn") == 0)
      field = field.substr(0, field.size() - 5) + ".angle_deg";
    rd.fail(field.empty() ? std::string("reference") : "reference." + field, why);
  }
  return r;
}

sim::ImuParams read_imu(const detail::StrictReader& rd, const YAML::Node& n) {
  rd.check_keys(n, "imu",
                {"rate_hz", "position", "accel_noise_std", "gyro_noise_std", "accel_bias",
                 "gyro_bias", "gyro_bias_random_walk"},
                {"mounting_deg"});
  sim::ImuParams m;
  const limits::Range accel_bias{-limits::kAccelNoise.hi, limits::kAccelNoise.hi, "[m/s^2]"};
  const limits::Range gyro_bias{-limits::kGyroNoise.hi, limits::kGyroNoise.hi, "[rad/s]"};
  m.rate_hz = rd.in_range(n["rate_hz"], "imu.rate_hz", limits::kImuRate);
  m.position = rd.vector_in_range<3>(n["position"], "imu.position", limits::kImuLever);
  if (rd.has(n, "mounting_deg"))  // roll, pitch, yaw of the sensor's axes [deg] -> [rad]
    m.mounting = rd.vector_in_range<3>(n["mounting_deg"], "imu.mounting_deg",
                                       limits::kImuMountingDeg) *
                 (M_PI / 180.0);
  m.accel_noise_std = rd.in_range(n["accel_noise_std"], "imu.accel_noise_std", limits::kAccelNoise);
  m.gyro_noise_std = rd.in_range(n["gyro_noise_std"], "imu.gyro_noise_std", limits::kGyroNoise);
  m.accel_bias = rd.vector_in_range<3>(n["accel_bias"], "imu.accel_bias", accel_bias);
  m.gyro_bias = rd.vector_in_range<3>(n["gyro_bias"], "imu.gyro_bias", gyro_bias);
  m.gyro_bias_random_walk = rd.in_range(n["gyro_bias_random_walk"], "imu.gyro_bias_random_walk",
                                        limits::kGyroRandomWalk);
  return m;
}

std::vector<sim::Disturbance> read_disturbances(const detail::StrictReader& rd, const YAML::Node& n,
                                                const sim::RobotParams& robot) {
  std::vector<sim::Disturbance> out;
  rd.expect_sequence(n, "disturbances");
  rd.max_entries(n, "disturbances", limits::kMaxDisturbances);
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = detail::index_key("disturbances", i);
    const YAML::Node d = n[i];
    rd.expect_map(d, p);
    if (!detail::StrictReader::has(d, "type")) rd.fail(d, p + ".type", "missing required key");
    const std::string type = rd.string(d["type"], p + ".type");
    sim::Disturbance x;
    if (type == "force") {
      rd.check_keys(d, p, {"type", "time", "force", "duration"}, {"frame", "point"});
      x.kind = sim::Disturbance::Kind::force;
      x.vector = rd.vector_in_range<3>(d["force"], p + ".force", limits::kForce);
      x.duration = rd.in_range(d["duration"], p + ".duration", limits::kDuration);
    } else if (type == "impulse") {
      rd.check_keys(d, p, {"type", "time", "impulse"}, {"frame", "point"});
      x.kind = sim::Disturbance::Kind::impulse;
      x.vector = rd.vector_in_range<3>(d["impulse"], p + ".impulse", limits::kImpulse);
      x.duration = 0.0;
    } else {
      rd.fail(d["type"], p + ".type", "must be 'force' or 'impulse', got '" + type + "'");
    }
    x.time = rd.non_negative(d["time"], p + ".time");
    x.frame = sim::Disturbance::Frame::world;
    if (detail::StrictReader::has(d, "frame")) {
      const std::string f = rd.string(d["frame"], p + ".frame");
      if (f == "body")
        x.frame = sim::Disturbance::Frame::body;
      else if (f != "world")
        rd.fail(d["frame"], p + ".frame", "must be 'world' or 'body', got '" + f + "'");
    }
    x.point = detail::StrictReader::has(d, "point")
                  ? rd.vector_in_range<3>(d["point"], p + ".point", limits::kBodyPoint)
                  : robot.com();
    out.push_back(x);
  }
  std::stable_sort(
      out.begin(), out.end(),
      [](const sim::Disturbance& a, const sim::Disturbance& b) { return a.time < b.time; });
  return out;
}

std::vector<sim::ImuFault> read_faults(const detail::StrictReader& rd, const YAML::Node& n,
                                       double duration) {
  std::vector<sim::ImuFault> out;
  rd.expect_sequence(n, "faults");
  rd.max_entries(n, "faults", limits::kMaxFaults);
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = detail::index_key("faults", i);
    const YAML::Node f = n[i];
    rd.expect_map(f, p);
    if (!detail::StrictReader::has(f, "type")) rd.fail(f, p + ".type", "missing required key");
    const std::string type = rd.string(f["type"], p + ".type");
    sim::ImuFault x;
    if (type == "imu_dropout") {
      rd.check_keys(f, p, {"type", "time", "duration"});
      x.kind = sim::ImuFault::Kind::dropout;
      x.duration = rd.in_range(f["duration"], p + ".duration", limits::kDuration);
    } else if (type == "gyro_bias_step") {
      rd.check_keys(f, p, {"type", "time"}, {"delta", "delta_y"});
      x.kind = sim::ImuFault::Kind::gyro_bias_step;
      const bool vec = detail::StrictReader::has(f, "delta");
      const bool pitch = detail::StrictReader::has(f, "delta_y");
      if (vec == pitch) rd.fail(f, p, "give exactly one of 'delta' (3 values) or 'delta_y'");
      const limits::Range delta{-limits::kGyroNoise.hi, limits::kGyroNoise.hi, "[rad/s]"};
      x.vector = vec ? Eigen::Vector3d(rd.vector_in_range<3>(f["delta"], p + ".delta", delta))
                     : Eigen::Vector3d(0.0, rd.in_range(f["delta_y"], p + ".delta_y", delta), 0.0);
    } else if (type == "accel_spike") {
      rd.check_keys(f, p, {"type", "time", "magnitude"}, {"duration", "rate_hz"});
      x.kind = sim::ImuFault::Kind::accel_spike;
      x.vector = rd.vector_in_range<3>(f["magnitude"], p + ".magnitude", limits::kSpikeMagnitude);
      if (detail::StrictReader::has(f, "rate_hz")) {
        x.rate_hz = rd.in_range(f["rate_hz"], p + ".rate_hz", limits::kSpikeRate);
        if (!(x.rate_hz > 0.0)) rd.fail(f["rate_hz"], p + ".rate_hz", "must be > 0 [1/s]");
        if (!detail::StrictReader::has(f, "duration"))
          rd.fail(f, p + ".duration", "required with rate_hz (the window) [s]");
        x.duration = rd.in_range(f["duration"], p + ".duration", limits::kDuration);
      } else if (detail::StrictReader::has(f, "duration")) {
        rd.fail(f["duration"], p + ".duration", "only with rate_hz (one spike has no window)");
      }
    } else {
      rd.fail(f["type"], p + ".type",
              "must be 'imu_dropout', 'gyro_bias_step' or 'accel_spike', got '" + type + "'");
    }
    x.start = rd.non_negative(f["time"], p + ".time");
    if (x.start > duration) rd.fail(f["time"], p + ".time", "starts after 'duration'");
    out.push_back(x);
  }
  return out;
}

bool read_bool(const detail::StrictReader& rd, const YAML::Node& n, const std::string& key) {
  if (n.IsScalar() && n.Tag() != "!") {
    const std::string v = n.Scalar();
    if (v == "true") return true;
    if (v == "false") return false;
  }
  rd.fail(n, key, "must be true or false");
}

/// command_limits.linear.x / .angular.z: diff_drive_controller's keys; min_velocity and
/// min_acceleration default to minus the maximum.
AxisLimits<double> read_axis_limits(const detail::StrictReader& rd, const YAML::Node& n,
                                    const std::string& p) {
  rd.check_keys(n, p, {},
                {"has_velocity_limits", "max_velocity", "min_velocity", "has_acceleration_limits",
                 "max_acceleration", "min_acceleration", "has_jerk_limits", "max_jerk"});
  using detail::StrictReader;
  AxisLimits<double> a;
  auto flag = [&](const char* k) {
    return StrictReader::has(n, k) && read_bool(rd, n[k], p + "." + k);
  };
  auto num = [&](const char* k, double dflt) {
    return StrictReader::has(n, k) ? rd.number(n[k], p + "." + k) : dflt;
  };
  a.has_velocity_limits = flag("has_velocity_limits");
  a.max_velocity = num("max_velocity", 0.0);
  a.min_velocity = num("min_velocity", -a.max_velocity);
  a.has_acceleration_limits = flag("has_acceleration_limits");
  a.max_acceleration = num("max_acceleration", 0.0);
  a.min_acceleration = num("min_acceleration", -a.max_acceleration);
  a.has_jerk_limits = flag("has_jerk_limits");
  a.max_jerk = num("max_jerk", 0.0);
  try {
    a.validate(p);
  } catch (const std::invalid_argument& e) {
    const auto [field, why] = detail::split_validate_message(e.what(), p + ".");
    rd.fail(n, p + "." + field, why);
  }
  return a;
}

CommandLimits<double> read_command_limits(const detail::StrictReader& rd, const YAML::Node& n) {
  rd.check_keys(n, "command_limits", {}, {"linear", "angular"});
  CommandLimits<double> c;
  if (detail::StrictReader::has(n, "linear")) {
    rd.check_keys(n["linear"], "command_limits.linear", {"x"});
    c.linear = read_axis_limits(rd, n["linear"]["x"], "command_limits.linear.x");
  }
  if (detail::StrictReader::has(n, "angular")) {
    rd.check_keys(n["angular"], "command_limits.angular", {"z"});
    c.angular = read_axis_limits(rd, n["angular"]["z"], "command_limits.angular.z");
  }
  return c;
}

/// governor: the slope speed governor's surface and margins; the robot's mass, wheel radius,
/// torque limit and geometry come from the robot file (slope_governor.hpp).
void read_governor(const detail::StrictReader& rd, const YAML::Node& n, Scenario& sc) {
  rd.check_keys(n, "governor", {},
                {"enabled", "friction", "torque_margin", "friction_margin", "max_acceleration",
                 "stop_distance"});
  SlopeGovernorConfig<double>& g = sc.governor;
  auto num = [&](const char* k, double& out) {
    if (detail::StrictReader::has(n, k)) out = rd.number(n[k], std::string("governor.") + k);
  };
  if (detail::StrictReader::has(n, "enabled"))
    sc.governor_enabled = read_bool(rd, n["enabled"], "governor.enabled");
  num("friction", g.friction);
  num("torque_margin", g.torque_margin);
  num("friction_margin", g.friction_margin);
  num("max_acceleration", g.max_acceleration);
  num("stop_distance", g.stop_distance);
}

/// The governor's robot model from the robot file (total mass, CoM, caster, wheels).
void governor_robot_model(const sim::RobotParams& robot, SlopeGovernorConfig<double>& g) {
  g.mass = robot.total_mass();
  g.wheel_radius = robot.wheel_radius;
  g.max_wheel_torque = robot.wheel_max_torque;
  g.com_ahead = robot.com().x();
  g.com_height = robot.com().z();
  g.caster_ahead = robot.caster_position.x();
}

}  // namespace

namespace detail {
ReferenceTrajectoryConfig<double> read_reference_section(const StrictReader& rd,
                                                         const YAML::Node& n) {
  return read_reference(rd, n);
}
}  // namespace detail

sim::PlantConfig Scenario::plant_config() const {
  sim::PlantConfig c;
  c.physics_dt = physics_dt;
  c.friction_normal = friction_normal;
  c.friction_iterations = friction_iterations;
  return c;
}

Pose2<double> Scenario::robot_start() const {
  const Pose2<double>& s = reference.start;
  const double c = std::cos(s.psi);
  const double n = std::sin(s.psi);
  return {s.x + c * initial_offset.x - n * initial_offset.y,
          s.y + n * initial_offset.x + c * initial_offset.y,
          wrap_angle(s.psi + initial_offset.psi)};
}

Scenario load_scenario_file(const std::string& path) {
  const detail::StrictReader rd(path);
  const YAML::Node root = rd.load_root();
  rd.check_keys(root, "", {"robot", "duration", "seed", "rates", "terrain", "reference", "imu"},
                {"initial_offset", "disturbances", "faults", "command_limits", "governor",
                 "physics"});
  Scenario sc;
  sc.file = path;
  sc.name = fs::path(path).stem().string();

  const std::string robot_rel = rd.string(root["robot"], "robot");
  fs::path robot_path(robot_rel);
  if (robot_path.is_relative()) robot_path = fs::path(path).parent_path() / robot_path;
  sc.robot_file = robot_path.lexically_normal().string();
  try {
    sc.robot = load_robot_file(sc.robot_file);
  } catch (const ConfigError& e) {
    rd.fail(root["robot"], "robot", std::string("robot file: ") + e.what());
  }

  sc.duration = rd.in_range(root["duration"], "duration", limits::kDuration);
  sc.seed = rd.unsigned_integer(root["seed"], "seed");

  const YAML::Node rates = root["rates"];
  rd.check_keys(rates, "rates", {"physics_dt", "control_dt"});
  sc.physics_dt = rd.in_range(rates["physics_dt"], "rates.physics_dt", limits::kPhysicsDt);
  sc.control_dt = rd.in_range(rates["control_dt"], "rates.control_dt", limits::kControlDt);
  try {
    sc.plant_config().validate();
  } catch (const std::invalid_argument& e) {
    rd.fail(rates["physics_dt"], "rates.physics_dt",
            detail::split_validate_message(e.what(), "PlantConfig.physics_dt").second);
  }
  if (detail::StrictReader::has(root, "physics")) {
    const YAML::Node physics = root["physics"];
    rd.check_keys(physics, "physics", {}, {"friction_normal", "friction_iterations"});
    if (detail::StrictReader::has(physics, "friction_normal")) {
      const std::string f = rd.string(physics["friction_normal"], "physics.friction_normal");
      if (!sim::parse_friction_normal(f, sc.friction_normal))
        rd.fail(physics["friction_normal"], "physics.friction_normal",
                "must be 'lcp', 'contact_law' or 'previous_step', got '" + f + "'");
    }
    if (detail::StrictReader::has(physics, "friction_iterations")) {
      const std::uint64_t n =
          rd.unsigned_integer(physics["friction_iterations"], "physics.friction_iterations");
      if (n > static_cast<std::uint64_t>(sim::PlantConfig::kMaxFrictionIterations))
        rd.fail(physics["friction_iterations"], "physics.friction_iterations",
                "must be at most " +
                    std::to_string(sim::PlantConfig::kMaxFrictionIterations) + ", got " +
                    std::to_string(n));
      sc.friction_iterations = static_cast<int>(n);
    }
  }
  if (!whole_multiple(sc.control_dt, sc.physics_dt))
    rd.fail(rates["control_dt"], "rates.control_dt",
            "must be a whole multiple of rates.physics_dt");
  if (sc.control_dt / sc.physics_dt > limits::kMaxControlRatio * (1.0 + 1e-9))
    rd.fail(rates["control_dt"], "rates.control_dt",
            "at most " + detail::StrictReader::format_bound(limits::kMaxControlRatio) +
                " physics steps per control step");

  sc.terrain = read_terrain(rd, root["terrain"]);
  sc.reference = read_reference(rd, root["reference"]);
  sc.imu = read_imu(rd, root["imu"]);
  try {
    sc.imu.validate();
  } catch (const std::invalid_argument& e) {
    const auto [field, why] = detail::split_validate_message(e.what(), "ImuParams.");
    rd.fail("imu." + field, why);
  }
  if (detail::StrictReader::has(root, "faults"))
    sc.imu.faults = read_faults(rd, root["faults"], sc.duration);
  if (!whole_multiple(1.0 / sc.imu.rate_hz, sc.physics_dt))
    rd.fail(root["imu"]["rate_hz"], "imu.rate_hz",
            "the IMU period must be a whole multiple of rates.physics_dt");
  const std::string too_long =
      run_length_problem(sc.duration, sc.physics_dt, sc.control_dt, sc.imu.rate_hz);
  if (!too_long.empty()) rd.fail(root["duration"], "duration", too_long);

  if (detail::StrictReader::has(root, "initial_offset"))
    sc.initial_offset = read_pose(rd, root["initial_offset"], "initial_offset", limits::kOffset);
  if (detail::StrictReader::has(root, "command_limits"))
    sc.command_limits = read_command_limits(rd, root["command_limits"]);
  governor_robot_model(sc.robot, sc.governor);
  sc.governor.friction = std::min(sc.robot.tyre_friction, sc.terrain.ground_friction);
  if (detail::StrictReader::has(root, "governor")) {
    read_governor(rd, root["governor"], sc);
    try {  // else checked when the governor is switched on (sim::ClosedLoop)
      sc.governor.validate();
    } catch (const std::invalid_argument& e) {
      const auto [field, why] = detail::split_validate_message(e.what(), "SlopeGovernorConfig.");
      rd.fail(root["governor"], "governor." + field, why);
    }
  }
  if (detail::StrictReader::has(root, "disturbances")) {
    sc.disturbances = read_disturbances(rd, root["disturbances"], sc.robot);
    for (std::size_t i = 0; i < sc.disturbances.size(); ++i)
      if (sc.disturbances[i].time > sc.duration)
        rd.fail(root["disturbances"], "disturbances", "a disturbance starts after 'duration'");
  }
  return sc;
}

std::string run_length_problem(double duration, double physics_dt, double control_dt,
                               double imu_rate_hz) {
  const auto fmt = [](double v) { return detail::StrictReader::format_bound(v); };
  const auto count = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", std::ceil(v));
    return std::string(buf);
  };
  if (!(duration >= limits::kDuration.lo && duration <= limits::kDuration.hi))
    return detail::StrictReader::range_message(limits::kDuration) + ", got " + fmt(duration);
  if (control_dt > duration * (1.0 + 1e-9))
    return "the control period rates.control_dt = " + fmt(control_dt) +
           " s is longer than the run (" + fmt(duration) + " s)";
  if (duration / physics_dt > limits::kMaxPhysicsSteps)
    return fmt(duration) + " s at rates.physics_dt = " + fmt(physics_dt) + " s is " +
           count(duration / physics_dt) + " physics steps, more than the " +
           count(limits::kMaxPhysicsSteps) + " allowed";
  if (duration / control_dt > limits::kMaxControlSteps)
    return fmt(duration) + " s at rates.control_dt = " + fmt(control_dt) + " s is " +
           count(duration / control_dt) + " control steps, more than the " +
           count(limits::kMaxControlSteps) + " allowed";
  if (duration * imu_rate_hz > limits::kMaxImuSamples)
    return fmt(duration) + " s at imu.rate_hz = " + fmt(imu_rate_hz) + " Hz is " +
           count(duration * imu_rate_hz) + " IMU samples, more than the " +
           count(limits::kMaxImuSamples) + " allowed";
  return "";
}

std::string physics_dt_problem(double physics_dt, double control_dt, double imu_rate_hz,
                               double duration) {
  const auto fmt = [](double v) { return detail::StrictReader::format_bound(v); };
  if (!(physics_dt >= limits::kPhysicsDt.lo && physics_dt <= limits::kPhysicsDt.hi))
    return detail::StrictReader::range_message(limits::kPhysicsDt) + ", got " + fmt(physics_dt);
  if (!whole_multiple(control_dt, physics_dt))
    return "the control period rates.control_dt = " + fmt(control_dt) +
           " s is not a whole multiple of it";
  if (control_dt / physics_dt > limits::kMaxControlRatio * (1.0 + 1e-9))
    return "more than " + fmt(limits::kMaxControlRatio) + " physics steps per control step";
  if (!whole_multiple(1.0 / imu_rate_hz, physics_dt))
    return "the IMU period 1 / imu.rate_hz = " + fmt(1.0 / imu_rate_hz) +
           " s is not a whole multiple of it";
  return run_length_problem(duration, physics_dt, control_dt, imu_rate_hz);
}

PathTerrainReport analyse_path_on_terrain(const Scenario& scenario, double dt,
                                          double search_width) {
  if (!(dt > 0.0) || !(search_width >= 0.0))
    throw std::invalid_argument(
        "analyse_path_on_terrain: dt must be > 0 and search_width >= 0 [s, m]");
  const ReferenceTrajectory<double> ref(scenario.reference);
  const sim::TerrainMap map(scenario.terrain);
  PathTerrainReport rep;
  rep.min_compensated_speed = INFINITY;
  rep.max_compensated_speed = 0.0;
  rep.min_lateral_support = search_width;
  const double step = 0.01;  // lateral search resolution [m]
  // Only the simulated span: a run shorter than its reference never meets the rest. At most
  // kMaxPathSamples samples (a longer span is sampled more coarsely than dt).
  const double span = std::min(ref.duration(), scenario.duration);
  const double dt_used = std::max(dt, span / kMaxPathSamples);
  for (double t = 0.0; t < span; t += dt_used) {
    const ReferenceSample<double> r = ref.evaluate(t);
    const sim::SurfacePoint s = map.surface_at(r.x, r.y);
    const double slope = s.slope_along(r.psi);
    rep.max_abs_slope = std::max(rep.max_abs_slope, std::abs(slope));
    const double v = r.v_r0 / std::cos(slope);
    rep.min_compensated_speed = std::min(rep.min_compensated_speed, v);
    rep.max_compensated_speed = std::max(rep.max_compensated_speed, v);
    if (ref.config().segments[r.segment].kind == SegmentKind::arc)
      rep.max_abs_slope_on_arcs = std::max(rep.max_abs_slope_on_arcs, std::abs(slope));
    // Across the path the surface height must not change (ramps are level across).
    const Eigen::Vector2d lat(-std::sin(r.psi), std::cos(r.psi));
    for (double d = step; d <= search_width + 1e-9; d += step) {
      bool edge = false;
      for (double side : {-1.0, 1.0}) {
        const Eigen::Vector2d q = Eigen::Vector2d(r.x, r.y) + side * d * lat;
        const sim::SurfacePoint o = map.surface_at(q.x(), q.y());
        // Expected height if the plane under the path continued sideways.
        const double expect = s.height + s.gradient.dot(q - Eigen::Vector2d(r.x, r.y));
        if (std::abs(o.height - expect) > 0.005) edge = true;
      }
      if (edge) {
        if (d < rep.min_lateral_support) {
          rep.min_lateral_support = d;
          rep.time_at_min_support = t;
        }
        break;
      }
    }
  }
  return rep;
}

}  // namespace io
}  // namespace lpv_tracker
