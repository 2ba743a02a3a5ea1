#include "lpv_tracker/sim/wiring.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "config_dir.hpp"
#include "lpv_tracker/io/gain_file.hpp"

namespace lpv_tracker {
namespace sim {

const char* to_string(ControllerKind k) noexcept {
  switch (k) {
    case ControllerKind::lpv:
      return "lpv";
    case ControllerKind::nonlinear:
      return "nonlinear";
    case ControllerKind::linear:
      return "linear";
  }
  return "unknown";
}

const char* to_string(EstimatorKind k) noexcept {
  switch (k) {
    case EstimatorKind::kalman:
      return "kf";
    case EstimatorKind::accelerometer:
      return "accel";
    case EstimatorKind::gyro:
      return "gyro";
    case EstimatorKind::truth:
      return "truth";
    case EstimatorKind::inclination:
      return "inclination";
  }
  return "unknown";
}

const char* to_string(PoseSource k) noexcept {
  switch (k) {
    case PoseSource::truth:
      return "truth";
    case PoseSource::odometry:
      return "odometry";
    case PoseSource::odometry_tilt:
      return "odometry-tilt";
  }
  return "unknown";
}

const char* to_string(TiltCompensationMode m) noexcept {
  switch (m) {
    case TiltCompensationMode::feedforward_only:
      return "feedforward";
    case TiltCompensationMode::whole_command:
      return "whole";
    case TiltCompensationMode::off:
      return "off";
  }
  return "unknown";
}

namespace {

/// The enum value whose to_string() is name, else SpecError(option) listing the choices.
template <typename E, std::size_t N>
E parse(const std::string& name, const char* option, const E (&values)[N]) {
  std::string list;
  for (E v : values) {
    if (name == to_string(v)) return v;
    list += (list.empty() ? "" : "|") + std::string(to_string(v));
  }
  throw SpecError(option, "'" + name + "' is not one of " + list);
}

io::GainFile load_gains(const char* option, const std::string& path, bool allow_unverified) {
  io::GainLoadOptions o;
  o.allow_unverified = allow_unverified;
  try {
    return io::load_gain_file(path, o);
  } catch (const std::exception& e) {
    throw SpecError(option, e.what());
  }
}

/// A slope-aware gain holds its D-region only for the omega command model it was designed for
/// (docs/design.md section 3.10): slope.omega_command body-rate (omega sent as the body z rate
/// unconverted) needs the body-rate conversion off, yaw-rate needs it on. SpecError("gains")
/// naming the flag to use otherwise. Note the opposite names: OmegaCommand::body_rate is
/// body_rate (the conversion) false.
void check_command_model(const io::GainFile& file, bool body_rate) {
  if (!file.slope) return;
  const bool designed_converted = file.slope->omega_command == OmegaCommand::yaw_rate;
  if (designed_converted == body_rate) return;
  const std::string what = file.path + ": slope.omega_command: ";
  if (body_rate)
    throw SpecError("gains",
                    what + "body-rate (designed for omega sent unconverted as the body z rate) "
                           "does not match the body-rate conversion that is on: run without "
                           "lpv_sim --body-rate (ROS ~body_rate false), or use a gain designed "
                           "with lpv_synth.py --omega-command yaw-rate");
  throw SpecError("gains",
                  what + "yaw-rate (designed for omega converted to the body z rate) needs the "
                         "body-rate conversion: run with lpv_sim --body-rate (ROS ~body_rate "
                         "true), or use a gain designed with lpv_synth.py --omega-command "
                         "body-rate");
}

}  // namespace

ControllerKind parse_controller_kind(const std::string& name) {
  static const ControllerKind all[] = {ControllerKind::lpv, ControllerKind::nonlinear,
                                       ControllerKind::linear};
  return parse(name, "controller", all);
}

EstimatorKind parse_estimator_kind(const std::string& name) {
  static const EstimatorKind all[] = {EstimatorKind::kalman, EstimatorKind::accelerometer,
                                      EstimatorKind::gyro, EstimatorKind::truth,
                                      EstimatorKind::inclination};
  return parse(name, "estimator", all);
}

PoseSource parse_pose_source(const std::string& name) {
  static const PoseSource all[] = {PoseSource::truth, PoseSource::odometry,
                                   PoseSource::odometry_tilt};
  return parse(name, "pose_source", all);
}

TiltCompensationMode parse_tilt_mode(const std::string& name) {
  static const TiltCompensationMode all[] = {TiltCompensationMode::feedforward_only,
                                             TiltCompensationMode::whole_command,
                                             TiltCompensationMode::off};
  return parse(name, "tilt_mode", all);
}

std::string default_gain_file(ControllerKind kind) {
  const std::string dir = detail::config_dir() + "/gains/";
  return kind == ControllerKind::linear ? dir + "linear.yaml" : dir + "paper.yaml";
}

std::string default_polytope_gain_file() {
  return detail::config_dir() + "/gains/paper.yaml";
}

void ControllerSpec::validate() const {
  if (kind != ControllerKind::nonlinear) gains.validate();
  if (kind == ControllerKind::linear && !gains.K1.isZero(0.0))
    throw SpecError("gains", (gains_file.empty() ? std::string("gains") : gains_file) +
                                 ": K1: must be zero for the linear controller (a fixed gain)");
  nonlinear.validate();
  tilt.validate();
  if (!std::isfinite(polytope_min) || !std::isfinite(polytope_max) || polytope_min > polytope_max)
    throw std::invalid_argument(
        "ControllerSpec.polytope_min/max: must be finite with min <= max [m/s]");
}

ControllerSpec load_controller_spec(const ControllerChoice& choice) {
  ControllerSpec spec;
  spec.kind = choice.kind;
  spec.nonlinear = choice.nonlinear;
  spec.tilt = choice.tilt;
  if (choice.kind != ControllerKind::nonlinear) {
    spec.gains_file = choice.gains.empty() ? default_gain_file(choice.kind) : choice.gains;
    const io::GainFile file = load_gains("gains", spec.gains_file, choice.allow_unverified_gains);
    check_command_model(file, choice.tilt.body_rate);
    spec.gains = file.schedule;
  }
  if (choice.kind == ControllerKind::lpv) {  // the LPV gain's own scheduling range
    spec.polytope_min = spec.gains.p_min;
    spec.polytope_max = spec.gains.p_max;
  } else {
    const std::string& file =
        choice.polytope_gains.empty() ? default_polytope_gain_file() : choice.polytope_gains;
    const GainSchedule<double> poly =
        load_gains("polytope_gains", file, choice.allow_unverified_gains).schedule;
    spec.polytope_min = poly.p_min;
    spec.polytope_max = poly.p_max;
  }
  spec.validate();
  return spec;
}

CommandLimiter<double> make_command_limiter(const CommandLimits<double>& limits) {
  try {
    return CommandLimiter<double>(limits);
  } catch (const std::invalid_argument& e) {
    throw SpecError("command_limits", e.what());
  }
}

std::unique_ptr<TrackingController<double>> make_controller(const ControllerSpec& spec) {
  spec.validate();
  switch (spec.kind) {
    case ControllerKind::lpv:
      return std::make_unique<LpvController<double>>(spec.gains, spec.tilt);
    case ControllerKind::nonlinear:
      return std::make_unique<NonlinearController<double>>(spec.nonlinear, spec.tilt);
    case ControllerKind::linear:
      return std::make_unique<LinearController<double>>(spec.gains.K0, spec.tilt);
  }
  throw SpecError("controller", "unknown controller kind");
}

double kalman_r_from_accel_noise(double accel_noise_std) noexcept {
  const double g = 9.81;
  return std::max(accel_noise_std * accel_noise_std / (g * g), 1e-8);
}

Estimators make_estimators(const EstimatorSpec& spec) {
  KalmanPitchConfig<double> k = spec.kalman;
  GyroPitchConfig<double> g;
  if (spec.initial_pitch) {
    k.init_pitch_from_accel = false;
    k.initial_pitch = *spec.initial_pitch;
    g.init_pitch_from_accel = false;
    g.initial_pitch = *spec.initial_pitch;
  } else {
    g.init_pitch_from_accel = true;  // eq. (22) needs a start
    g.initial_pitch = 0.0;
  }
  if (!spec.imu_correction.rotation.allFinite() || !spec.imu_correction.gyro_bias.allFinite())
    throw std::invalid_argument("EstimatorSpec.imu_correction: must be finite");
  InclinationFilterConfig<double> incl = spec.inclination;
  if (spec.initial_pitch) {
    incl.init_from_accel = false;
    incl.initial_pitch = *spec.initial_pitch;
    incl.initial_roll = spec.initial_roll.value_or(0.0);
  }
  return Estimators{KalmanPitchFilter<double>(k), AccelerometerPitch<double>(),
                    GyroPitch<double>(g), InclinationFilter<double>(incl), spec.imu_correction};
}

ImuSampleTimingConfig<double> imu_timing_config(double gap_timeout, double imu_period) {
  if (!(imu_period < gap_timeout))
    throw SpecError("imu_gap_timeout", "must be longer than the IMU period (" +
                                           std::to_string(imu_period) + " s)");
  ImuSampleTimingConfig<double> c;
  c.gap_timeout = gap_timeout;
  c.nominal_period = imu_period;
  c.validate();
  return c;
}

}  // namespace sim
}  // namespace lpv_tracker
