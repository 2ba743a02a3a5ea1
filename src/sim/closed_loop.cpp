#include "lpv_tracker/sim/closed_loop.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "lpv_tracker/diff_drive.hpp"
#include "lpv_tracker/imu_sample_timing.hpp"
#include "lpv_tracker/pitch_estimator.hpp"
#include "lpv_tracker/wheel_odometry.hpp"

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

void ClosedLoopOptions::validate() const {
  if (controller != ControllerKind::nonlinear) gains.validate();
  if (controller == ControllerKind::linear && !gains.K1.isZero(0.0))
    throw std::invalid_argument(
        "ClosedLoopOptions.gains.K1: must be zero for the fixed-gain linear controller");
  nonlinear.validate();
  kalman.validate();
  if (!(max_tilt > 0.0) || !(max_tilt < 1.5707963267948966))
    throw std::invalid_argument("ClosedLoopOptions.max_tilt: must be in (0, pi/2) [rad]");
  if (!(imu_gap_timeout > 0.0) || !std::isfinite(imu_gap_timeout))
    throw std::invalid_argument("ClosedLoopOptions.imu_gap_timeout: must be finite and > 0 [s]");
  if (!std::isfinite(polytope_min) || !std::isfinite(polytope_max) || polytope_min > polytope_max)
    throw std::invalid_argument(
        "ClosedLoopOptions.polytope_min/max: must be finite with min <= max [m/s]");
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
                                                   "push_active"};
  return columns;
}

void append_csv(const TraceRow& r, std::string& out) {
  const double values[] = {r.t,           r.x,          r.y,        r.z,         r.psi,
                           r.theta_true,  r.theta_hat,  r.bias_hat, r.bias_true, r.theta_kf,
                           r.theta_accel, r.theta_gyro, r.x_r,      r.y_r,       r.psi_r,
                           r.v_r0,        r.v_r,        r.omega_r,  r.v_cmd,     r.omega_cmd,
                           r.e1,          r.e2,         r.e3,       r.p,         r.ground_speed,
                           r.wheel_left,  r.wheel_right};
  char buf[64];
  for (double v : values) {
    std::snprintf(buf, sizeof buf, "%.9g,", v);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "%u,%d,%d,%d,%d\n", static_cast<unsigned>(r.status),
                int(r.param_clamped), int(r.tilt_clamped), int(r.outside_polytope),
                int(r.push_active));
  out += buf;
}

namespace {

std::unique_ptr<TrackingController<double>> make_controller(const ClosedLoopOptions& o,
                                                            double max_tilt) {
  TiltCompensationConfig<double> tilt;
  tilt.mode = o.tilt_mode;
  tilt.max_tilt = max_tilt;
  switch (o.controller) {
    case ControllerKind::lpv:
      return std::make_unique<LpvController<double>>(o.gains, tilt);
    case ControllerKind::nonlinear:
      return std::make_unique<NonlinearController<double>>(o.nonlinear, tilt);
    case ControllerKind::linear:
      return std::make_unique<LinearController<double>>(o.gains.K0, tilt);
  }
  throw std::invalid_argument("ClosedLoopOptions.controller: unknown kind");
}

}  // namespace

struct ClosedLoop::Impl {
  io::Scenario scenario;
  ClosedLoopOptions options;
  ReferenceTrajectory<double> reference;
  Plant plant;
  ImuModel imu;
  std::unique_ptr<TrackingController<double>> controller;
  KalmanPitchFilter<double> kalman;
  AccelerometerPitch<double> accel;
  GyroPitch<double> gyro;
  WheelOdometry<double> odometry;
  DiffDriveConfig<double> diff_drive;
  std::vector<StampedImuSample> samples;
  TraceRow row;
  double duration = 0;
  std::uint64_t steps = 0;
  ImuSampleTiming<double> imu_timing;

  Impl(const io::Scenario& s, const ClosedLoopOptions& o)
      : scenario(s),
        options(o),
        reference(s.reference),
        plant(s.robot, s.terrain, s.plant_config(), s.robot_start(), s.seed),
        imu(s.imu, plant.config().gravity, s.seed ^ 0x9E3779B97F4A7C15ull),
        controller(make_controller(o, o.max_tilt)),
        kalman(kalman_config(o, plant.state().pitch)),
        accel(),
        gyro(gyro_config(o, plant.state().pitch)),
        odometry(odometry_config(s, o)),
        imu_timing(imu_timing_config(o, imu.period())) {
    const PlantState& st = plant.state();
    odometry.reset({st.position.x(), st.position.y(), st.position.z(), st.yaw}, st.left.angle,
                   st.right.angle);
    diff_drive.wheel_radius = s.robot.wheel_radius;
    diff_drive.track_width = s.robot.track;
    diff_drive.max_wheel_speed = s.robot.wheel_max_speed;
    diff_drive.validate();
    duration = s.duration > 0 ? s.duration : reference.duration();
    // Enough for every sample of one control period; step() never grows it.
    samples.reserve(ImuModel::kCapacity);
    for (const Disturbance& d : s.disturbances) plant.schedule(d);
  }

  static KalmanPitchConfig<double> kalman_config(const ClosedLoopOptions& o, double pitch0) {
    KalmanPitchConfig<double> c = o.kalman;
    if (o.estimators_start_at_known_pitch) {
      c.init_pitch_from_accel = false;
      c.initial_pitch = pitch0;
    }
    return c;
  }

  static GyroPitchConfig<double> gyro_config(const ClosedLoopOptions& o, double pitch0) {
    GyroPitchConfig<double> c;
    c.init_pitch_from_accel = !o.estimators_start_at_known_pitch;  // eq. (22) needs a start
    c.initial_pitch = o.estimators_start_at_known_pitch ? pitch0 : 0.0;
    return c;
  }

  static ImuSampleTimingConfig<double> imu_timing_config(const ClosedLoopOptions& o,
                                                         double imu_period) {
    if (!(imu_period < o.imu_gap_timeout))
      throw std::invalid_argument(
          "ClosedLoopOptions.imu_gap_timeout: must be longer than the "
          "IMU period (" +
          std::to_string(imu_period) + " s)");
    ImuSampleTimingConfig<double> c;
    c.gap_timeout = o.imu_gap_timeout;
    c.nominal_period = imu_period;
    return c;
  }

  static WheelOdometryConfig<double> odometry_config(const io::Scenario& s,
                                                     const ClosedLoopOptions& o) {
    WheelOdometryConfig<double> c;
    c.wheel_radius = s.robot.wheel_radius;
    c.track_width = s.robot.track;
    c.tilt_correction = o.pose_source == PoseSource::odometry_tilt;
    return c;
  }

  const TraceRow& step() {
    // Sense: drain the IMU samples of the last period into all three estimators.
    samples.clear();
    while (imu.has_sample() && samples.size() < samples.capacity()) {
      samples.push_back(imu.pop());
      const StampedImuSample& m = samples.back();
      const ImuSampleInterval<double> in = imu_timing.next(m.time);  // dropouts: coast
      kalman.coast(in.gap);
      kalman.update(m.measured, in.dt_rate);  // eqs. (23)-(25)
      accel.update(m.measured, in.dt);        // eq. (21)
      gyro.update(m.measured, in.dt_rate);    // eq. (22): held over a gap
    }
    const PlantState& st = plant.state();
    double theta_hat = 0;
    switch (options.estimator) {
      case EstimatorKind::kalman:
        theta_hat = kalman.estimate().pitch;
        break;
      case EstimatorKind::accelerometer:
        theta_hat = accel.estimate().pitch;
        break;
      case EstimatorKind::gyro:
        theta_hat = gyro.estimate().pitch;
        break;
      case EstimatorKind::truth:
        theta_hat = st.pitch;
        break;
    }

    Pose2<double> pose = st.pose2();
    if (options.pose_source != PoseSource::truth) {
      odometry.update_angles(st.left.angle, st.right.angle, theta_hat);
      const TiltedPose<double>& q = odometry.pose();
      pose = {q.x, q.y, q.psi};
    }

    // Control and actuate.
    const ReferenceSample<double> ref = reference.evaluate(st.time);
    const ControlResult<double> u = controller->compute(pose, ref, theta_hat);
    const WheelSpeeds<double> w = to_wheel_speeds(u.command, diff_drive);
    plant.set_wheel_speed_targets(w.left, w.right);

    TraceRow& r = row;
    r.t = st.time;
    r.x = st.position.x();
    r.y = st.position.y();
    r.z = st.position.z();
    r.psi = st.yaw;
    r.theta_true = st.pitch;
    r.theta_hat = theta_hat;
    r.bias_hat = kalman.estimate().bias;
    r.bias_true = -imu.gyro_bias().y();  // paper sign: omega_y(paper) = -omega_y(FLU)
    r.theta_kf = kalman.estimate().pitch;
    r.theta_accel = accel.estimate().pitch;
    r.theta_gyro = gyro.estimate().pitch;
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
    r.status = u.status;
    r.param_clamped = u.has(kParameterClamped);
    r.tilt_clamped = u.has(kTiltClamped);
    r.outside_polytope = !ref.finished && (u.v_r < options.polytope_min - 1e-9 ||
                                           u.v_r > options.polytope_max + 1e-9);
    r.push_active = st.push_active;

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
  return impl_->duration;
}
bool ClosedLoop::finished() const noexcept {
  return impl_->plant.time() >= impl_->duration - 1e-9;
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
