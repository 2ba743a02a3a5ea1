#include "lpv_tracker/sim/closed_loop.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lpv_tracker/diff_drive.hpp"
#include "lpv_tracker/imu_sample_timing.hpp"
#include "lpv_tracker/pitch_estimator.hpp"
#include "lpv_tracker/sim/decimal_g9.hpp"
#include "lpv_tracker/sim/plant_rig.hpp"
#include "lpv_tracker/slope_governor.hpp"
#include "lpv_tracker/wheel_slope.hpp"
#include "lpv_tracker/wheel_odometry.hpp"

namespace lpv_tracker {
namespace sim {

void ClosedLoopOptions::validate() const {
  if (!(max_tilt > 0.0) || !(max_tilt < 1.5707963267948966))
    throw std::invalid_argument("ClosedLoopOptions.max_tilt: must be in (0, pi/2) [rad]");
  if (!std::isfinite(polytope_min) || !std::isfinite(polytope_max) || polytope_min > polytope_max)
    throw std::invalid_argument(
        "ClosedLoopOptions.polytope_min/max: must be finite with min <= max [m/s]");
  try {
    controller_spec().validate();  // gains (K1 = 0 for linear), nonlinear
  } catch (const SpecError& e) {
    throw std::invalid_argument(std::string("ClosedLoopOptions.") + e.what());
  }
  kalman.validate();
  inclination.validate();
  if (!(imu_gap_timeout > 0.0) || !std::isfinite(imu_gap_timeout))
    throw std::invalid_argument("ClosedLoopOptions.imu_gap_timeout: must be finite and > 0 [s]");
  if (!(model_wheel_radius >= 0.0) || !std::isfinite(model_wheel_radius))
    throw std::invalid_argument(
        "ClosedLoopOptions.model_wheel_radius: must be finite and >= 0 (0 = the plant's) [m]");
  if (!(model_track >= 0.0) || !std::isfinite(model_track))
    throw std::invalid_argument(
        "ClosedLoopOptions.model_track: must be finite and >= 0 (0 = the plant's) [m]");
}

namespace {
/// The controller side's robot: the plant's with ClosedLoopOptions::model_wheel_radius and
/// model_track where they are set.
RobotParams model_robot(const io::Scenario& s, const ClosedLoopOptions& o) {
  RobotParams r = s.robot;
  if (o.model_wheel_radius > 0.0) r.wheel_radius = o.model_wheel_radius;
  if (o.model_track > 0.0) r.track = o.model_track;
  return r;
}
}  // namespace

ControllerSpec ClosedLoopOptions::controller_spec() const {
  ControllerSpec c;
  c.kind = controller;
  c.gains = gains;
  c.nonlinear = nonlinear;
  c.tilt.mode = tilt_mode;
  c.tilt.max_tilt = max_tilt;
  c.tilt.body_rate = body_rate;
  c.polytope_min = polytope_min;
  c.polytope_max = polytope_max;
  return c;
}

void ClosedLoopOptions::set_controller(const ControllerSpec& c) {
  controller = c.kind;
  gains = c.gains;
  nonlinear = c.nonlinear;
  tilt_mode = c.tilt.mode;
  max_tilt = c.tilt.max_tilt;
  body_rate = c.tilt.body_rate;
  polytope_min = c.polytope_min;
  polytope_max = c.polytope_max;
}

const std::vector<std::string>& trace_columns() {
  static const std::vector<std::string> columns = {"t",
                                                   "x",
                                                   "y",
                                                   "z",
                                                   "psi",
                                                   "theta_true",
                                                   "theta_hat",
                                                   "bias_hat",
                                                   "bias_true",
                                                   "theta_kf",
                                                   "theta_accel",
                                                   "theta_gyro",
                                                   "x_r",
                                                   "y_r",
                                                   "psi_r",
                                                   "v_r0",
                                                   "v_r",
                                                   "omega_r",
                                                   "v_cmd",
                                                   "omega_cmd",
                                                   "e1",
                                                   "e2",
                                                   "e3",
                                                   "p",
                                                   "ground_speed",
                                                   "wheel_left",
                                                   "wheel_right",
                                                   "status",
                                                   "param_clamped",
                                                   "tilt_clamped",
                                                   "outside_polytope",
                                                   "push_active",
                                                   "roll_true",
                                                   "theta_incl",
                                                   "roll_incl",
                                                   "incl_slip"};
  return columns;
}

namespace {
/// `v` as printf's "%.9g" writes it (write_g9), without printf's format parsing and locale;
/// then `sep`.
void append_g9(double v, char sep, std::string& out) {
  char buf[32];
  char* end = write_g9(buf, v);
  *end = sep;
  out.append(buf, end + 1);
}

void append_int(unsigned v, char sep, std::string& out) {
  char buf[16];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf - 1, v);
  *r.ptr = sep;
  out.append(buf, r.ptr + 1);
}
}  // namespace

void append_csv(const TraceRow& r, std::string& out) {
  const double values[] = {r.t,           r.x,          r.y,        r.z,         r.psi,
                           r.theta_true,  r.theta_hat,  r.bias_hat, r.bias_true, r.theta_kf,
                           r.theta_accel, r.theta_gyro, r.x_r,      r.y_r,       r.psi_r,
                           r.v_r0,        r.v_r,        r.omega_r,  r.v_cmd,     r.omega_cmd,
                           r.e1,          r.e2,         r.e3,       r.p,         r.ground_speed,
                           r.wheel_left,  r.wheel_right};
  for (double v : values) append_g9(v, ',', out);
  append_int(static_cast<unsigned>(r.status), ',', out);
  for (bool b : {r.param_clamped, r.tilt_clamped, r.outside_polytope, r.push_active})
    append_int(b ? 1u : 0u, ',', out);
  append_g9(r.roll_true, ',', out);
  append_g9(r.theta_incl, ',', out);
  append_g9(r.roll_incl, ',', out);
  append_int(r.incl_slip ? 1u : 0u, '\n', out);
}

const char* imu_csv_header() {
  return "t,ax,ay,az,gx,gy,gz\n";
}

void append_imu_csv(const StampedImuSample& s, std::string& out) {
  const auto& f = s.measured.specific_force;
  const auto& w = s.measured.angular_rate;
  append_g9(s.time, ',', out);
  for (int i = 0; i < 3; ++i) append_g9(f(i), ',', out);
  for (int i = 0; i < 3; ++i) append_g9(w(i), i < 2 ? ',' : '\n', out);
}

struct ClosedLoop::Impl {
  io::Scenario scenario;
  ClosedLoopOptions options;
  ReferenceTrajectory<double> reference;
  PlantRig rig;
  RobotParams model;  ///< the controller side's robot (model_robot)
  DiffDriveConfig<double> drive;  ///< the command -> wheel speed conversion, on `model`
  Plant& plant = rig.plant;
  ImuModel& imu = rig.imu;
  std::unique_ptr<TrackingController<double>> controller;
  CommandLimiter<double> limiter;  ///< the scenario's command_limits (off by default)
  Estimators estimators;
  WheelOdometry<double> odometry;
  std::vector<StampedImuSample> samples;
  TraceRow row;
  std::uint64_t steps = 0;
  ImuSampleTiming<double> imu_timing;
  std::unique_ptr<SlopeGovernor<double>> governor;  ///< options.governor
  WheelSlopeDelay<double> wheel_slope;              ///< options.wheel_slope
  double last_left_angle = 0, last_right_angle = 0;  ///< encoder angles of the last step [rad]

  Impl(const io::Scenario& s, const ClosedLoopOptions& o)
      : scenario(s),
        options(o),
        reference(s.reference),
        rig(s),
        model(model_robot(s, o)),
        drive(diff_drive_config(model)),
        controller(make_controller(o.controller_spec())),
        limiter(limiter_for(s)),
        estimators(make_estimators(estimator_spec(s, o, plant.state()))),
        odometry(odometry_config(s, o)),
        imu_timing(timing_config(o, imu.period())),
        governor(make_governor(s, o)),
        wheel_slope(WheelSlopeConfig<double>{0.5 * std::abs(s.robot.caster_position.x())}) {
    const PlantState& st = plant.state();
    wheel_slope.reset(st.pitch);  // at rest on known ground, as the estimators
    last_left_angle = st.left.angle;
    last_right_angle = st.right.angle;
    odometry.reset({st.position.x(), st.position.y(), st.position.z(), st.yaw}, st.left.angle,
                   st.right.angle);
    // Enough for every sample of one control period; step() never grows it.
    samples.reserve(ImuModel::kCapacity);
  }

  static CommandLimiter<double> limiter_for(const io::Scenario& s) {
    try {
      return make_command_limiter(s.command_limits);
    } catch (const SpecError& e) {
      throw std::invalid_argument(s.file + ": " + e.what());
    }
  }

  static EstimatorSpec estimator_spec(const io::Scenario& s, const ClosedLoopOptions& o,
                                      const PlantState& start) {
    EstimatorSpec e;
    e.kalman = o.kalman;
    e.imu_correction = o.imu_correction;
    e.inclination = o.inclination;
    e.inclination.imu_position = s.imu.position;  // the robot's geometry
    e.inclination.axle_height = model_robot(s, o).wheel_radius;
    if (o.estimators_start_at_known_pitch) {
      e.initial_pitch = start.pitch;
      e.initial_roll = start.roll;
    }
    return e;
  }

  static ImuSampleTimingConfig<double> timing_config(const ClosedLoopOptions& o,
                                                     double imu_period) {
    try {
      return imu_timing_config(o.imu_gap_timeout, imu_period);
    } catch (const SpecError& e) {
      throw std::invalid_argument("ClosedLoopOptions." + e.option() + ": " + e.what());
    }
  }

  static std::unique_ptr<SlopeGovernor<double>> make_governor(const io::Scenario& s,
                                                              const ClosedLoopOptions& o) {
    if (!o.governor) return nullptr;
    try {
      return std::make_unique<SlopeGovernor<double>>(s.governor);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(s.file + ": governor: " + e.what());
    }
  }

  static WheelOdometryConfig<double> odometry_config(const io::Scenario& s,
                                                     const ClosedLoopOptions& o) {
    WheelOdometryConfig<double> c;
    const RobotParams m = model_robot(s, o);
    c.wheel_radius = m.wheel_radius;
    c.track_width = m.track;
    c.tilt_correction = o.pose_source == PoseSource::odometry_tilt;
    return c;
  }

  const TraceRow& step() {
    // Sense: drain the IMU samples of the last period into all three estimators.
    samples.clear();
    bool slip_in_period = false;
    while (imu.has_sample() && samples.size() < samples.capacity()) {
      samples.push_back(imu.pop());
      const StampedImuSample& m = samples.back();
      // dropouts: the Kalman filter coasts (ImuSampleTiming, KalmanPitchFilter::coast)
      const OdometrySample<double> odo =
          options.inclination_odometry
              ? odometry_from_wheel_rates(m.wheel_left_rate, m.wheel_right_rate,
                                          model.wheel_radius)
              : OdometrySample<double>{};
      estimators.update(m.measured, odo, imu_timing.next(m.time));
      slip_in_period = slip_in_period || estimators.inclination.estimate().slip;
    }
    const PlantState& st = plant.state();
    const PitchEstimate<double>* selected = estimators.selected(options.estimator);
    const double theta_hat = selected ? selected->pitch : st.pitch;  // truth: the plant's
    // the slope under the driven wheels (options.wheel_slope), from the encoders' distance
    const double ds = 0.5 * model.wheel_radius *
                      (st.left.angle - last_left_angle + st.right.angle - last_right_angle);
    last_left_angle = st.left.angle;
    last_right_angle = st.right.angle;
    const double theta_wheels = wheel_slope.update(ds, theta_hat);
    const double theta_control = options.wheel_slope ? theta_wheels : theta_hat;
    const double phi_hat = selected ? selected->roll : st.roll;  // 0 but the inclination filter

    Pose2<double> pose = st.pose2();
    if (options.pose_source != PoseSource::truth) {
      // the heading turns by dg cos(phi) / cos(theta) whatever the command model (body_rate.hpp)
      odometry.update_angles(st.left.angle, st.right.angle, theta_control, phi_hat);
      const TiltedPose<double>& q = odometry.pose();
      pose = {q.x, q.y, q.psi};
    }

    // Control and actuate.
    // the slope governor time-scales the reference from theta_hat (off: the reference at t)
    const ReferenceSample<double> ref =
        governor ? governor->step(reference, theta_hat, scenario.control_dt).sample
                 : reference.evaluate(st.time);
    ControlResult<double> u = controller->compute_body_rate(pose, ref, theta_control, phi_hat);
    // the scenario's command limits (none by default: the command passes unchanged)
    const LimitedCommand<double> lim = limiter.limit(u.command, scenario.control_dt);
    u.command = lim.command;
    u.status |= lim.flags;
    const WheelSpeeds<double> w = to_wheel_speeds(u.command, drive);
    plant.set_wheel_speed_targets(w.left, w.right);

    TraceRow& r = row;
    r.t = st.time;
    r.x = st.position.x();
    r.y = st.position.y();
    r.z = st.position.z();
    r.psi = st.yaw;
    r.theta_true = st.pitch;
    r.theta_hat = theta_hat;
    r.bias_hat = estimators.kalman.estimate().bias;
    r.bias_true = -imu.gyro_bias().y();  // paper sign: omega_y(paper) = -omega_y(FLU)
    r.theta_kf = estimators.kalman.estimate().pitch;
    r.theta_accel = estimators.accel.estimate().pitch;
    r.theta_gyro = estimators.gyro.estimate().pitch;
    r.roll_true = st.roll;
    r.theta_incl = estimators.inclination.estimate().pitch;
    r.roll_incl = estimators.inclination.estimate().roll;
    r.x_r = ref.x;
    r.y_r = ref.y;
    r.psi_r = ref.psi;
    r.v_r0 = ref.v_r0;
    r.v_r = u.v_r;
    r.omega_r = ref.omega_r;
    r.v_cmd = u.command.v;
    r.omega_cmd = u.command.omega;
    r.e1 = u.error(0);
    r.e2 = u.error(1);
    r.e3 = u.error(2);
    r.p = u.p;
    r.ground_speed = st.ground_speed;
    r.wheel_left = w.left;
    r.wheel_right = w.right;
    r.status = u.status.bits();
    r.param_clamped = u.has(ControlFlag::parameter_clamped);
    r.tilt_clamped = u.has(ControlFlag::tilt_clamped);
    r.outside_polytope = !ref.finished && (u.v_r < options.polytope_min - 1e-9 ||
                                           u.v_r > options.polytope_max + 1e-9);
    r.push_active = st.push_active;
    r.incl_slip = slip_in_period;

    plant.step(scenario.control_dt, &imu);
    ++steps;
    return r;
  }
};

ClosedLoop::ClosedLoop(const io::Scenario& scenario, const ClosedLoopOptions& options) {
  options.validate();
  impl_ = std::make_unique<Impl>(scenario, options);
}
ClosedLoop::~ClosedLoop() = default;
ClosedLoop::ClosedLoop(ClosedLoop&&) noexcept = default;
ClosedLoop& ClosedLoop::operator=(ClosedLoop&&) noexcept = default;

const TraceRow& ClosedLoop::step() {
  return impl_->step();
}
std::uint64_t ClosedLoop::imu_gaps() const noexcept {
  return impl_->imu_timing.gaps();
}
const std::vector<StampedImuSample>& ClosedLoop::last_imu_samples() const noexcept {
  return impl_->samples;
}
double ClosedLoop::time() const noexcept {
  return impl_->plant.time();
}
double ClosedLoop::duration() const noexcept {
  return impl_->rig.duration;
}
bool ClosedLoop::finished() const noexcept {
  return impl_->plant.time() >= impl_->rig.duration - 1e-9;
}
std::uint64_t ClosedLoop::steps() const noexcept {
  return impl_->steps;
}
const Plant& ClosedLoop::plant() const noexcept {
  return impl_->plant;
}
const io::Scenario& ClosedLoop::scenario() const noexcept {
  return impl_->scenario;
}
const ClosedLoopOptions& ClosedLoop::options() const noexcept {
  return impl_->options;
}

}  // namespace sim
}  // namespace lpv_tracker
