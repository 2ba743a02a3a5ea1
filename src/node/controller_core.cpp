#include "lpv_tracker/node/controller_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "lpv_tracker/tracking_error.hpp"

namespace lpv_tracker {
namespace node {

namespace {

constexpr std::int64_t kNsPerSec = 1000000000;

bool finite3(const Vector3<double>& v) noexcept {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

/// In lockstep (sync_imu) the plant needs an answer per step: never quiet after the end.
CommandSafetyConfig safety_config(const ControllerCoreConfig& c) {
  CommandSafetyConfig s = c.safety;
  s.quiet_after_end = s.quiet_after_end && !c.sync_imu;
  return s;
}

}  // namespace

double to_seconds(std::int64_t ns) noexcept {
  std::int64_t sec = ns / kNsPerSec, nsec = ns % kNsPerSec;
  if (nsec < 0) {  // normalised as ros::Duration: 0 <= nsec < 1e9
    nsec += kNsPerSec;
    --sec;
  }
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
}

Stamp stamp_from_seconds(double t) noexcept {
  return static_cast<Stamp>(std::llround(t * 1e9));
}

void ControllerCoreConfig::validate() const {
  auto need = [](bool ok, const char* field, const char* why) {
    if (!ok) throw std::invalid_argument(std::string("ControllerCoreConfig.") + field + ": " + why);
  };
  controller.validate();
  need(estimator != sim::EstimatorKind::truth, "estimator",
       "must be kalman, accelerometer, gyro or inclination");
  kalman.validate();
  need(imu_correction.rotation.allFinite() && imu_correction.gyro_bias.allFinite(),
       "imu_correction", "must be finite");
  inclination.validate();
  need(std::isfinite(initial_pitch) && std::abs(initial_pitch) < 1.5707963267948966,
       "initial_pitch", "must be finite and within (-pi/2, pi/2) [rad]");
  need(std::isfinite(odom_timeout) && odom_timeout > 0, "odom_timeout",
       "must be finite and > 0 [s]");
  need(std::isfinite(imu_timeout) && imu_timeout > 0, "imu_timeout", "must be finite and > 0 [s]");
  need(accel_range > 0, "accel_range", "must be > 0 [m/s^2] (+infinity disables)");
  need(gyro_range > 0, "gyro_range", "must be > 0 [rad/s] (+infinity disables)");
  imu_timing.validate();
  need(!sync_imu || trigger == Trigger::odom, "sync_imu", "needs trigger odom");
  need(std::isfinite(diagnostic_period) && diagnostic_period > 0, "diagnostic_period",
       "must be finite and > 0 [s]");
  need(std::isfinite(out_of_order_warn_hold) && out_of_order_warn_hold >= 0,
       "out_of_order_warn_hold", "must be finite and >= 0 [s]");
  need(std::isfinite(clock_tolerance) && clock_tolerance >= 0, "clock_tolerance",
       "must be finite and >= 0 [s]");
  need(std::isfinite(control_period) && control_period > 0, "control_period",
       "must be finite and > 0 [s]");
  safety.validate();
  path_timing.validate();
}

ControllerCore::ControllerCore(ControllerCoreConfig config)
    : cfg_((config.validate(), std::move(config))),
      controller_(sim::make_controller(cfg_.controller)),
      safety_(safety_config(cfg_), sim::make_command_limiter(cfg_.safety.limits)),
      imu_timing_(cfg_.imu_timing) {
  if (cfg_.reference) reference_.emplace(*cfg_.reference);
  if (cfg_.initial_pitch_source != InitialPitchSource::odom) build_estimators(cfg_.initial_pitch);
}

ControllerCore::~ControllerCore() = default;

void ControllerCore::build_estimators(double pitch0) {
  sim::EstimatorSpec e;
  e.kalman = cfg_.kalman;
  e.imu_correction = cfg_.imu_correction;
  e.inclination = cfg_.inclination;
  if (cfg_.initial_pitch_source == InitialPitchSource::accel) {
    e.kalman.init_pitch_from_accel = true;  // both from the first usable accelerometer sample
    e.kalman.initial_pitch = 0.0;
  } else {
    e.initial_pitch = pitch0;
  }
  estimators_ = sim::make_estimators(e);
}

void ControllerCore::set_timed_reference(std::shared_ptr<const TimedReference> reference) {
  timed_ = std::move(reference);
  unanchored_.reset();
  safety_.restart_reference();  // a new reference: a latched pose jump clears
}

RuntimeTuning ControllerCore::tuning() const {
  RuntimeTuning t;
  t.limits = safety_.config().limits;
  t.kalman_q = cfg_.kalman.q;
  t.kalman_r = cfg_.kalman.r;
  t.tilt_mode = controller_->tilt_config().mode;
  t.path_timing = cfg_.path_timing;
  return t;
}

std::string ControllerCore::retune(const RuntimeTuning& t) {
  // Everything checked before anything changes.
  const std::pair<const AxisLimits<double>*, const char*> axes[] = {
      {&t.limits.linear, "linear"}, {&t.limits.angular, "angular"}};
  for (const auto& [axis, name] : axes) {
    try {
      axis->validate(name);
    } catch (const std::invalid_argument& e) {  // "linear.max_velocity: why"
      std::string what = e.what();
      what[std::strlen(name)] = '_';
      return what;
    }
  }
  if (!(std::isfinite(t.kalman_q) && t.kalman_q > 0.0))
    return "kalman_q: must be finite and > 0";
  if (!(std::isfinite(t.kalman_r) && t.kalman_r > 0.0))
    return "kalman_r: must be finite and > 0 [rad^2]";
  try {
    t.path_timing.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  // Then applied: nothing below throws on validated values.
  safety_.set_limits(t.limits);
  cfg_.safety.limits = t.limits;
  cfg_.kalman.q = t.kalman_q;
  cfg_.kalman.r = t.kalman_r;
  if (estimators_) estimators_->kalman.set_noise(t.kalman_q, t.kalman_r);
  controller_->set_tilt_mode(t.tilt_mode);
  cfg_.controller.tilt.mode = t.tilt_mode;
  cfg_.path_timing = t.path_timing;
  return "";
}

/// A planner's path as the core's timed reference.
class PathTimedReference final : public TimedReference {
 public:
  explicit PathTimedReference(PathReference path) : path_(std::move(path)) {}
  ReferenceSample<double> evaluate(double t) const noexcept override { return path_.evaluate(t); }
  double start_time() const noexcept override { return path_.start_time(); }
  const PathReference& path() const noexcept { return path_; }
  void start_at(double t) noexcept { path_.start_at(t); }

 private:
  PathReference path_;
};

const PathReference* ControllerCore::offer_path(std::vector<TimedPose> poses, Stamp now) {
  PathOffer offer;
  offer.end = cfg_.safety.on_reference_end;
  return offer_path(std::move(poses), now, offer);
}

const PathReference* ControllerCore::offer_path(std::vector<TimedPose> poses, Stamp now,
                                                const PathOffer& offer) {
  PathTimingConfig<double> timing = path_timing_now();  // an untimed path's limits
  if (offer.speed_scale > 0.0 && offer.speed_scale < 1.0) timing.speed_factor *= offer.speed_scale;
  if (offer.max_speed > 0.0) timing.max_velocity = std::min(timing.max_velocity, offer.max_speed);
  const double start = std::isnan(offer.start_time) ? seconds(now) : offer.start_time;
  std::shared_ptr<PathTimedReference> path;
  try {  // the whole new reference first: the current one stays if this throws
    path = std::make_shared<PathTimedReference>(
        make_path_reference(std::move(poses), timing, start));
  } catch (const std::invalid_argument& e) {
    reject_path(e.what(), now);
    return nullptr;
  }
  // An untimed path starts at the first control step with fresh odometry (in lockstep the
  // clock may not run yet when it arrives); until then it holds its start.
  unanchored_ = path->path().timed() ? nullptr : path;
  timed_ = path;
  reference_.reset();  // a goal's path also replaces the scenario's reference
  safety_.restart_reference(offer.end);  // a new reference: a latched pose jump, a halt clear
  return &path->path();
}

/// config().path_timing with the slope hook: the speed capped to cos(theta_hat) of the limit
/// (eq. 11's compensated command within it) while the tilt compensation is on.
PathTimingConfig<double> ControllerCore::path_timing_now() const {
  PathTimingConfig<double> timing = cfg_.path_timing;
  const PitchEstimate<double>* est =
      estimators_ ? estimators_->selected(cfg_.estimator) : nullptr;
  const TiltCompensationConfig<double>& tilt = cfg_.controller.tilt;
  if (est && std::isfinite(est->pitch) && tilt.mode != TiltCompensationMode::off)
    timing.speed_factor *= slope_speed_factor(std::min(std::abs(est->pitch), tilt.max_tilt));
  return timing;
}

void ControllerCore::reject_path(const std::string& why, Stamp now) {
  ++paths_rejected_;
  last_path_rejected_ = now;
  path_error_ = why;
}

double ControllerCore::seconds(Stamp t) noexcept {
  if (!have_origin_) {
    origin_ = t;
    have_origin_ = true;
  }
  return to_seconds(t - origin_);
}

double ControllerCore::path_start_time(Stamp now) noexcept {
  const double clock = seconds(now);
  if (have_odom_ && cfg_.sync_imu) return odom_t_;  // lockstep: the plant's stamps are the clock
  return have_odom_ && std::abs(clock - odom_t_) <= cfg_.odom_timeout ? odom_t_ : clock;
}

bool ControllerCore::recent(std::uint64_t count, Stamp last) const noexcept {
  return count > 0 && std::abs(to_seconds(now_ - last)) < cfg_.out_of_order_warn_hold;
}

// --- inputs ---------------------------------------------------------------------------------

/// A message stamped 0 (header.stamp unset) is ignored: it would start the reference (or fix
/// the time origin) at the epoch. Counted; the inputs diagnostic names it.
bool ControllerCore::reject_zero_stamp(Stamp stamp, Stamp now) noexcept {
  if (stamp != 0) return false;
  ++zero_stamps_;
  last_zero_stamp_ = now;
  return true;
}

Reaction ControllerCore::on_odometry(const OdometrySample& m, Stamp now) {
  now_ = now;
  odom_stamp_zero_ = reject_zero_stamp(m.stamp, now);
  if (odom_stamp_zero_) return try_control_on_odom(InputVerdict::zero_stamp);
  const double t = seconds(m.stamp);
  // Older than the newest message (replayed, re-ordered): dropped, or it would replace the
  // newer pose. Unless the newest is ahead of the clock by more than clock_tolerance: the
  // clock went back (rosbag loop, restarted simulation) or it was stamped in the future.
  if (have_odom_ && t < odom_t_ && odom_t_ - seconds(now) <= cfg_.clock_tolerance) {
    ++odom_out_of_order_;
    last_odom_out_of_order_ = now;
    return {InputVerdict::out_of_order, odom_t_ - t, nullptr};
  }
  odom_t_ = t;
  have_odom_ = true;
  odom_stamp_ = m.stamp;
  odom_invalid_ = !m.finite;
  if (!m.finite) {
    ++invalid_odom_;
  } else {
    pose_ = m.pose;
    have_good_pose_ = true;
    speeds_.add(t, m.speed);
    safety_.on_pose(m.pose, t);  // the pose-jump gate
    if (!estimators_) {  // initial pitch from odometry: the robot starts at a known pitch
      build_estimators(m.pitch);
      imu_t_ = odom_t_;  // the pitch is fresh as of this stamp
      have_imu_ = true;
    }
  }
  // The scenario's reference starts at the first finite odometry (nonzero stamp, see above)
  // stamped within [-clock_tolerance, odom_timeout] of the clock (lockstep: the first one).
  const double age = seconds(now) - t;
  const bool on_time = cfg_.sync_imu || (age <= cfg_.odom_timeout && -age <= cfg_.clock_tolerance);
  if (!have_ref_start_ && m.finite && on_time) {
    ref_t0_ = odom_t_;
    have_ref_start_ = true;
  }
  if (cfg_.trigger == Trigger::odom) pending_ = true;
  return try_control_on_odom(m.finite ? InputVerdict::used : InputVerdict::invalid);
}

Reaction ControllerCore::on_plant_truth(Stamp state_stamp, Stamp imu_stamp, Stamp now) {
  now_ = now;
  sync_stamp_ = state_stamp;
  sync_imu_stamp_ = imu_stamp;
  return try_control_on_odom(InputVerdict::used);
}

bool ControllerCore::in_range(const ImuSample<double>& s) const noexcept {
  return s.specific_force.cwiseAbs().maxCoeff() <= cfg_.accel_range &&
         s.angular_rate.cwiseAbs().maxCoeff() <= cfg_.gyro_range;
}

Reaction ControllerCore::on_imu(const StampedImu& m, Stamp now) {
  now_ = now;
  imu_stamp_zero_ = reject_zero_stamp(m.stamp, now);
  if (imu_stamp_zero_) return try_control_on_odom(InputVerdict::zero_stamp);
  last_imu_stamp_ = m.stamp;
  const double t = seconds(m.stamp);
  if (!finite3(m.sample.specific_force) || !finite3(m.sample.angular_rate) || !std::isfinite(t)) {
    imu_invalid_ = true;
    ++invalid_imu_;
    imu_last_verdict_ = InputVerdict::invalid;
    return try_control_on_odom(InputVerdict::invalid);
  }
  // Implausible (beyond the sensor's full scale: a corrupted message) or in unknown axes: not
  // fed to the estimators, as a missing sample (the next one's spacing may be a gap).
  const InputVerdict rejected = !in_range(m.sample) ? InputVerdict::out_of_range
                                : !m.mounting.known ? InputVerdict::no_mounting
                                                    : InputVerdict::used;
  imu_last_verdict_ = rejected;
  if (rejected == InputVerdict::out_of_range) {
    ++imu_out_of_range_;
    last_imu_out_of_range_ = now;
    return try_control_on_odom(rejected);
  }
  if (rejected == InputVerdict::no_mounting) {
    ++imu_mounting_unknown_;
    last_imu_mounting_unknown_ = now;
    return try_control_on_odom(rejected);
  }
  imu_invalid_ = false;
  // Older than the newest sample (replayed, re-ordered): dropped, as odometry; it would reset
  // the estimators and, as the newest, make the IMU look stale. Unless the newest is ahead of
  // the clock by more than clock_tolerance (time went back: rosbag loop, restarted simulation;
  // or stamped in the future): then the estimators reset (dt < 0).
  if (have_imu_newest_ && t < imu_newest_t_ &&
      imu_newest_t_ - seconds(now) <= cfg_.clock_tolerance) {
    ++imu_out_of_order_;
    last_imu_out_of_order_ = now;
    return {InputVerdict::out_of_order, imu_newest_t_ - t, nullptr};
  }
  imu_newest_t_ = t;
  have_imu_newest_ = true;
  if (!estimators_) return {InputVerdict::waiting, 0.0, nullptr};  // until the first odometry
  // dt since the previous sample; a spacing over the gap timeout is a dropout that the
  // estimators coast through, as in sim::ClosedLoop (ImuSampleTiming, KalmanPitchFilter::coast).
  // The inclination filter's odometry: the speed at this stamp (odometry_speed.hpp).
  const lpv_tracker::OdometrySample<double> odo =
      cfg_.inclination_odometry ? speeds_.at(t, cfg_.odom_timeout)
                                : lpv_tracker::OdometrySample<double>{};
  if (m.mounting.aligned) {
    estimators_->update(m.sample, odo, imu_timing_.next(t));
  } else {  // into the body axes (FLU); the calibration (imu_correction) follows in update()
    ImuSample<double> body;
    body.specific_force = m.mounting.rotation * m.sample.specific_force;
    body.angular_rate = m.mounting.rotation * m.sample.angular_rate;
    estimators_->update(body, odo, imu_timing_.next(t));
  }
  imu_t_ = t;
  have_imu_ = true;
  return try_control_on_odom(InputVerdict::used);
}

Reaction ControllerCore::on_timer(Stamp now) {
  now_ = now;
  if (cfg_.trigger == Trigger::timer)
    return {InputVerdict::used, 0.0, &control(have_origin_ ? seconds(now) : 0.0, now)};
  // Watchdog: odometry stopped (or stamped ahead of the clock). Not in lockstep (sync_imu): the
  // plant drives the clock and stops it when it stops, and the clock may reach the node well
  // after the odometry sent after it (roscpp subscribes to /clock without TCP_NODELAY): a
  // watchdog would fire on a late clock and answer the plant's state with a spurious zero.
  const double age = have_odom_ ? seconds(now) - odom_t_ : 0.0;
  if (!cfg_.sync_imu && have_odom_ && (age > cfg_.odom_timeout || -age > cfg_.clock_tolerance))
    return {InputVerdict::used, 0.0, &control(seconds(now), now)};
  return {};
}

/// trigger odom: one control step per odometry message; with sync_imu once the plant's truth of
/// the same stamp came and the IMU sample it names is in (deterministic lockstep).
Reaction ControllerCore::try_control_on_odom(InputVerdict verdict) {
  if (cfg_.trigger != Trigger::odom || !pending_) return {verdict, 0.0, nullptr};
  if (cfg_.sync_imu && (sync_stamp_ != odom_stamp_ || last_imu_stamp_ < sync_imu_stamp_))
    return {verdict, 0.0, nullptr};
  pending_ = false;
  return {verdict, 0.0, &control(odom_t_, odom_stamp_)};
}

// --- control step (no allocation) -----------------------------------------------------------

/// The time since the previous step [s] for the command limits: the stamps' (the clock's for
/// a timer step), or control_period for the first step, a step of the same stamp or after a
/// pause longer than odom_timeout (the robot was commanded zero or nothing meanwhile).
double ControllerCore::step_dt(double t_now) noexcept {
  const double dt = t_now - last_step_t_;
  const bool known = have_step_t_ && dt > 0.0 && dt <= cfg_.odom_timeout;
  last_step_t_ = t_now;  // also when time went back: from here
  have_step_t_ = true;
  return known ? dt : cfg_.control_period;
}

/// The plausibility gate, the end of the reference and the command limits
/// (command_safety.hpp), on the controller's command in out_.cmd.
void ControllerCore::apply_safety(const ControlResult<double>& u,
                                  const ReferenceSample<double>& ref, double t_now) {
  const bool have_reference = reference_ || timed_;
  const bool error_known = have_reference && (u.valid() || have_good_pose_);
  const Vector3<double> e =
      u.valid() ? u.error : (error_known ? tracking_error(pose_, ref) : Vector3<double>::Zero());
  safety_step_ = safety_.step(out_.cmd, e, error_known && finite3(e),
                              have_reference && ref.finished, t_now, step_dt(t_now));
  out_.cmd = safety_step_.cmd;
  out_.publish_cmd = safety_step_.publish;
  out_.halted = safety_step_.halted;
}

const ControlStep& ControllerCore::control(double t_now, Stamp stamp) {
  double odom_age = have_odom_ ? t_now - odom_t_ : INFINITY;
  const double imu_age = have_imu_ ? t_now - imu_t_ : INFINITY;
  // Trigger odom: the odometry against the clock too (ahead of it: a stamp in the future), but
  // not in lockstep, where the plant's stamps are the clock.
  if (have_odom_ && cfg_.trigger == Trigger::odom && !cfg_.sync_imu)
    odom_age = std::min(odom_age, seconds(now_) - odom_t_);
  // Fresh = stamped at most the timeout before t_now and at most clock_tolerance after it: a
  // stamp farther ahead (clock jumped back, or a sender's clock ahead) would otherwise count
  // as fresh until t_now catches up; within the tolerance it is scheduling jitter.
  const bool odom_stale =
      !have_odom_ || odom_age > cfg_.odom_timeout || -odom_age > cfg_.clock_tolerance;
  const bool imu_stale =
      !have_imu_ || imu_age > cfg_.imu_timeout || -imu_age > cfg_.clock_tolerance;
  const bool invalid = odom_invalid_ || imu_invalid_;
  ++steps_;

  ControlResult<double> u;
  u.status = ControlFlag::invalid_input;
  ReferenceSample<double> ref;
  double tr = 0.0;
  if (reference_) {  // the scenario's: time 0 = the first good odometry
    tr = have_ref_start_ ? odom_t_ - ref_t0_ : 0.0;
    ref = reference_->evaluate(tr);
  } else if (timed_) {  // a planner's: absolute stamps
    if (unanchored_ && !odom_stale) {  // an untimed path starts now
      unanchored_->start_at(odom_t_);
      unanchored_.reset();
    }
    tr = odom_t_ - timed_->start_time();
    ref = timed_->evaluate(odom_t_);
  }
  const bool no_reference = !reference_ && !timed_;
  const PitchEstimate<double>* est =
      estimators_ ? estimators_->selected(cfg_.estimator) : nullptr;
  // est->roll: the inclination filter's; the other estimators' is 0 (body_rate.hpp)
  if (!odom_stale && !imu_stale && !invalid && !no_reference && est)
    u = controller_->compute_body_rate(pose_, ref, est->pitch, est->roll);
  const bool zero = !u.valid();
  out_.cmd.v = zero ? 0.0 : u.command.v;
  out_.cmd.omega = zero ? 0.0 : u.command.omega;
  apply_safety(u, ref, t_now);  // gate, end of the reference, limits: out_.cmd, publish_cmd
  out_.reference_s = ref.s;

  TrackingStatusData& s = out_.status;
  s.stamp = stamp;
  s.odom_stale = odom_stale;
  s.imu_stale = imu_stale;
  s.input_invalid = invalid;
  s.no_reference = no_reference;
  fill_status(u, ref, tr);
  s.status |= safety_step_.limits.bits();
  s.command_limited = !safety_step_.limits.empty();
  s.pose_jump = safety_step_.fault == GateFault::pose_jump;
  s.tracking_error_exceeded = safety_step_.fault == GateFault::tracking_error;
  s.reference_end_stop = safety_step_.at_end;
  s.cmd_published = out_.publish_cmd;
  s.stamp_zero = odom_stamp_zero_ || imu_stamp_zero_;
  limited_ += s.command_limited ? 1 : 0;
  gate_stops_ += safety_step_.fault != GateFault::none ? 1 : 0;

  zero_commands_ += zero ? 1 : 0;
  param_clamped_ += s.param_clamped ? 1 : 0;
  tilt_clamped_ += s.tilt_clamped ? 1 : 0;
  outside_ += s.outside_polytope ? 1 : 0;
  update_diagnostics(odom_age, imu_age, odom_stale, imu_stale, zero, u, stamp);
  s.step = steps_;
  s.diagnostics_published = diagnostics_published_;
  s.imu_out_of_range = imu_out_of_range_;
  s.imu_mounting_unknown = imu_mounting_unknown_;
  s.paths_rejected = paths_rejected_;
  s.imu_time_resets = imu_timing_.backwards();
  return out_;
}

void ControllerCore::fill_status(const ControlResult<double>& u, const ReferenceSample<double>& ref,
                                 double tr) {
  TrackingStatusData& s = out_.status;
  const bool zero = !u.valid();
  // eq. (6) also while the command is zero (stale IMU, no reference yet...), from the last
  // good pose: the status keeps telling how far the robot is from the reference.
  const Vector3<double> e = zero && have_good_pose_ ? tracking_error(pose_, ref) : u.error;
  s.e1 = e(0);
  s.e2 = e(1);
  s.e3 = e(2);
  s.x_r = ref.x;
  s.y_r = ref.y;
  s.psi_r = ref.psi;
  s.v_r0 = ref.v_r0;
  s.omega_r = ref.omega_r;
  s.reference_time = tr;
  s.v_r = u.v_r;
  s.p = u.p;
  s.v_cmd = out_.cmd.v;
  s.omega_cmd = out_.cmd.omega;
  const PitchEstimate<double>* est =
      estimators_ ? estimators_->selected(cfg_.estimator) : nullptr;
  s.pitch = est ? est->pitch : NAN;
  s.bias = estimators_ ? estimators_->kalman.estimate().bias : NAN;
  s.pitch_kf = estimators_ ? estimators_->kalman.estimate().pitch : NAN;
  s.pitch_accel = estimators_ ? estimators_->accel.estimate().pitch : NAN;
  s.pitch_gyro = estimators_ ? estimators_->gyro.estimate().pitch : NAN;
  s.status = u.status.bits();
  s.param_clamped = u.has(ControlFlag::parameter_clamped);
  s.tilt_clamped = u.has(ControlFlag::tilt_clamped);
  const sim::ControllerSpec& c = cfg_.controller;
  s.outside_polytope = !zero && !ref.finished &&
                       (u.v_r < c.polytope_min - 1e-9 || u.v_r > c.polytope_max + 1e-9);
  s.reference_finished = ref.finished;
}

// --- diagnostics ----------------------------------------------------------------------------

InputsDiagnostic ControllerCore::inputs_level(double odom_age, double imu_age, bool odom_stale,
                                              bool imu_stale, bool zero) const noexcept {
  InputsDiagnostic d;
  const DiagnosticLevel error = DiagnosticLevel::error, warn = DiagnosticLevel::warn;
  d.message = "inputs fresh and finite";
  if (odom_invalid_) {
    d.level = error, d.message = "non-finite odometry: cmd_vel zero";
  } else if (imu_invalid_) {
    d.level = error, d.message = "non-finite IMU sample: cmd_vel zero";
  } else if (odom_stale) {
    d.level = error;
    d.message = odom_stamp_zero_ ? "odometry stamped 0 (header.stamp unset): ignored: cmd_vel zero"
                : !have_odom_    ? "no odometry received yet: cmd_vel zero"
                : odom_age < 0.0
                    ? "odometry stamped ahead of the clock by more than clock_tolerance (time "
                      "went backwards?): cmd_vel zero"
                    : "odometry stale (older than odom_timeout): cmd_vel zero";
  } else if (imu_stale) {
    d.level = error, d.message = imu_stale_message(imu_age);
  } else if (!reference_ && !timed_) {
    d.level = error;
    d.message = paths_rejected_ > 0 ? "reference path rejected, no earlier one: cmd_vel zero"
                                    : "no reference path received yet: cmd_vel zero";
  } else if (zero) {
    d.level = error, d.message = "controller rejected its input: cmd_vel zero";
  } else if (recent(zero_stamps_, last_zero_stamp_)) {
    d.level = warn, d.message = "odometry or IMU stamped 0 (header.stamp unset): ignored";
  } else if (recent(odom_out_of_order_, last_odom_out_of_order_)) {
    d.level = warn, d.message = "odometry out of order (older than the newest message): dropped";
  } else if (recent(imu_out_of_order_, last_imu_out_of_order_)) {
    d.level = warn, d.message = "IMU out of order (older than the newest sample): dropped";
  } else if (recent(paths_rejected_, last_path_rejected_)) {
    d.level = warn, d.message = "new reference path rejected: following the previous one";
  } else if (recent(imu_out_of_range_, last_imu_out_of_range_)) {
    d.level = warn, d.message = "IMU sample beyond accel_range / gyro_range: rejected";
  } else if (recent(imu_mounting_unknown_, last_imu_mounting_unknown_)) {
    d.level = warn, d.message = "IMU sample of unknown mounting (no tf to base_frame): rejected";
  }
  return d;
}

const char* ControllerCore::imu_stale_message(double imu_age) const noexcept {
  if (!have_imu_ && imu_last_verdict_ == InputVerdict::out_of_range)
    return "no IMU sample within accel_range / gyro_range yet: cmd_vel zero";
  if (!have_imu_ && imu_last_verdict_ == InputVerdict::no_mounting)
    return "IMU mounting unknown (no tf from base_frame to the IMU's frame): cmd_vel zero";
  if (imu_stamp_zero_) return "IMU stamped 0 (header.stamp unset): ignored: cmd_vel zero";
  if (!have_imu_) return "no IMU sample received yet: cmd_vel zero";
  if (imu_age < 0.0)
    return "IMU stamped ahead of the clock by more than clock_tolerance (time went backwards?): "
           "cmd_vel zero";
  if (imu_last_verdict_ == InputVerdict::out_of_range)
    return "IMU stale: samples beyond accel_range / gyro_range rejected: cmd_vel zero";
  if (imu_last_verdict_ == InputVerdict::no_mounting)
    return "IMU stale: samples of unknown mounting (no tf to base_frame) rejected: cmd_vel zero";
  return "IMU stale (older than imu_timeout): cmd_vel zero";
}

ControlDiagnostic ControllerCore::control_level(const ControlResult<double>& u) const noexcept {
  ControlDiagnostic d;
  d.message = "tracking";
  const DiagnosticLevel error = DiagnosticLevel::error, warn = DiagnosticLevel::warn;
  const ControlFlags limits = safety_step_.limits;
  if (safety_step_.fault == GateFault::pose_jump) {
    d.level = error;
    d.message =
        "pose jump: odometry moved farther than the velocity limits allow (odom_jump_factor): "
        "stopped until a new reference";
  } else if (safety_step_.fault == GateFault::tracking_error) {
    d.level = error;
    d.message = "unreachable reference: tracking error beyond max_tracking_error / "
                "max_heading_error: stopped";
  } else if (safety_step_.halted) {  // OK: a goal canceled or aborted
    d.message = out_.publish_cmd ? "stop requested: stopping"
                                 : "stop requested: stopped (cmd_vel quiet)";
  } else if (safety_step_.at_end) {  // OK at rest
    d.message = out_.publish_cmd ? "reference finished: stopping"
                                 : "reference finished: stopped (cmd_vel quiet)";
  } else if (out_.status.reference_finished) {
    d.message = "reference finished: holding its end pose";
  } else if (limits.has(ControlFlag::velocity_limited)) {
    d.level = warn, d.message = "command at its velocity limit (scaled, curvature kept)";
  } else if (limits.has(ControlFlag::acceleration_limited)) {
    d.level = warn, d.message = "command at its acceleration limit";
  } else if (limits.has(ControlFlag::jerk_limited)) {
    d.level = warn, d.message = "command at its jerk limit";
  } else if (u.has(ControlFlag::tilt_clamped)) {
    d.level = DiagnosticLevel::warn, d.message = "pitch estimate clamped at max_tilt_deg";
  } else if (u.has(ControlFlag::parameter_clamped)) {
    d.level = DiagnosticLevel::warn, d.message = "scheduling parameter clamped to [p_min, p_max]";
  } else if (out_.status.outside_polytope) {
    d.level = DiagnosticLevel::warn, d.message = "compensated speed v_r outside the polytope";
  }
  return d;
}

void ControllerCore::update_diagnostics(double odom_age, double imu_age, bool odom_stale,
                                        bool imu_stale, bool zero, const ControlResult<double>& u,
                                        Stamp stamp) {
  InputsDiagnostic in = inputs_level(odom_age, imu_age, odom_stale, imu_stale, zero);
  ControlDiagnostic ct = control_level(u);
  const bool changed = in.level != published_in_level_ || ct.level != published_ct_level_ ||
                       std::strcmp(in.message, published_in_msg_) != 0 ||
                       std::strcmp(ct.message, published_ct_msg_) != 0 ||
                       paths_rejected_ != published_paths_rejected_;  // each one says why
  const double since = to_seconds(stamp - last_diag_);
  const bool due = !have_diag_ || since >= cfg_.diagnostic_period || since < 0.0;
  out_.publish_diagnostics = changed || due;
  out_.transition = InputsTransition::none;
  if (!out_.publish_diagnostics) return;
  in.odom_age = odom_age;
  in.imu_age = imu_age;
  in.invalid_odom = invalid_odom_;
  in.invalid_imu = invalid_imu_;
  in.zero_commands = zero_commands_;
  in.imu_gaps = imu_timing_.gaps();
  in.imu_time_resets = imu_timing_.backwards();
  in.odom_out_of_order = odom_out_of_order_;
  in.imu_out_of_order = imu_out_of_order_;
  in.imu_out_of_range = imu_out_of_range_;
  in.imu_mounting_unknown = imu_mounting_unknown_;
  in.paths_rejected = paths_rejected_;
  in.path_error = path_error_.c_str();
  ct.param_clamped = param_clamped_;
  ct.tilt_clamped = tilt_clamped_;
  ct.outside_polytope = outside_;
  ct.steps = steps_;
  ct.limited = limited_;
  ct.gate_stops = gate_stops_;
  ct.jump_distance = safety_.jump_distance();
  in.zero_stamps = zero_stamps_;
  out_.inputs = in;
  out_.control = ct;
  published_in_level_ = in.level;
  published_ct_level_ = ct.level;
  published_in_msg_ = in.message;
  published_ct_msg_ = ct.message;
  published_paths_rejected_ = paths_rejected_;
  ++diagnostics_published_;
  last_diag_ = stamp;
  have_diag_ = true;
  if (in.level != logged_in_level_) {
    if (in.level == DiagnosticLevel::error) out_.transition = InputsTransition::to_error;
    if (in.level == DiagnosticLevel::ok && steps_ > 1)
      out_.transition = InputsTransition::recovered;
    logged_in_level_ = in.level;
  }
}

}  // namespace node
}  // namespace lpv_tracker
