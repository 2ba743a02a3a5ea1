// The tracking controller as a node, without ROS: it takes stamped samples (odometry, IMU, the
// plant's sync stamps, timer ticks) and answers with control steps (a command, the tracking
// status and, when due, the diagnostics), all plain data. lpv_tracker_controller (ROS 1) is a
// thin adapter around it; its rules are tested here without a master
// (tests/node/test_controller_core.cpp, test_controller_safety.cpp).
//
// The rules (docs/design.md section 6, docs/ros.md):
//   - Freshness: odometry / IMU count as fresh when stamped at most odom_timeout / imu_timeout
//     before the step's time and at most clock_tolerance after it (scheduling jitter; farther
//     ahead of the clock is not fresh). With trigger odom the odometry is also checked against
//     the clock, except in lockstep (sync_imu). Stale, non-finite or missing input, or no
//     reference yet, gives a zero command and an ERROR diagnostic.
//   - Time: stamps are int64 nanoseconds throughout (no ros::Duration on untrusted stamps); a
//     message stamped 0 is ignored (ERROR while it is the newest, WARN for
//     out_of_order_warn_hold); the scenario's reference starts at the first finite odometry with
//     a nonzero stamp within [-clock_tolerance, odom_timeout] of the clock (lockstep: the first
//     finite one).
//   - Ordering: a message stamped before the newest one of its topic is dropped (WARN for
//     out_of_order_warn_hold of clock time), unless the newest is ahead of the clock by more than
//     clock_tolerance (time went backwards: a looping bag, a restarted simulation): then it is
//     taken, and the estimators reset on the negative dt.
//   - IMU dropouts: a spacing over the gap timeout is coasted through (ImuSampleTiming,
//     KalmanPitchFilter::coast), as sim::ClosedLoop does.
//   - IMU plausibility and mounting: a finite sample with a component beyond accel_range or
//     gyro_range (in the sensor's axes), or whose mounting is unknown, is rejected (not fed to
//     the estimators, counted; a missing sample for the timing); an accepted one is rotated into
//     the body axes by its mounting, then corrected by the calibrated mounting and gyro bias
//     (imu_correction) in sim::Estimators::update, as in lpv_sim.
//   - Inclination filter odometry: each IMU sample gets the odometry's speed at its stamp
//     (OdometrySpeedHistory, odometry_speed.hpp: the line through the two newest odometry
//     messages stamped before it), unless inclination_odometry is off.
//   - Body rate: with controller.tilt.body_rate the command's omega is the body z rate, from
//     the selected estimator's pitch and roll (the inclination filter's; 0 for the others).
//   - Paths: a planner's path is built (make_path_reference: timed, or untimed and
//     time-parameterised within path_timing, starting at the first control step with fresh
//     odometry) and validated completely before it replaces the current reference; a rejected
//     one is counted and reported, and the current reference stays.
//   - Triggering: timer (a step per tick) or odom (a step per odometry message, the timer being a
//     watchdog for stopped odometry); with sync_imu, the step waits for the plant's sync stamps
//     of the odometry's instant and for the IMU sample they name (deterministic lockstep).
//   - Command: the controller's command, or zero, goes through CommandSafety
//     (command_safety.hpp): the pose-jump and tracking-error gate, the end of the reference
//     (stop then quiet, or hold) and the command limits, every step, stops included.
//   - Diagnostics: published when a level or message changes, or every diagnostic_period of
//     stamp time; at most one per step.
// Stamps are integer nanoseconds (ros::Time::toNSec()); times are seconds since the first stamp
// seen, computed as ros::Duration::toSec() does, so the adapter changes no arithmetic.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lpv_tracker/imu_sample_timing.hpp"
#include "lpv_tracker/kalman_pitch_filter.hpp"
#include "lpv_tracker/imu_mounting.hpp"
#include "lpv_tracker/inclination_filter.hpp"
#include "lpv_tracker/node/command_safety.hpp"
#include "lpv_tracker/node/odometry_speed.hpp"
#include "lpv_tracker/node/path_reference.hpp"
#include "lpv_tracker/path_timing.hpp"
#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/sim/wiring.hpp"
#include "lpv_tracker/tracking_controller.hpp"
#include "lpv_tracker/types.hpp"

namespace lpv_tracker {
namespace node {

/// A time stamp [ns] (ros::Time::toNSec()); 0 = none.
using Stamp = std::int64_t;

/// A duration [ns] in seconds, exactly as ros::Duration::toSec() computes it.
double to_seconds(std::int64_t ns) noexcept;
/// t [s] as a Stamp (rounded to the nanosecond), for tests and tools.
Stamp stamp_from_seconds(double t) noexcept;

enum class Trigger { timer, odom };
/// Where the estimators' initial pitch comes from: the first odometry (the robot starts at rest
/// at the pitch it reports: the estimators are built then), the first accelerometer sample, or
/// a given value.
enum class InitialPitchSource { odom, accel, value };

class PathTimedReference;

/// A reference in stamp time (seconds since the core's first stamp, see seconds()), e.g. a
/// planner's timed path.
class TimedReference {
 public:
  virtual ~TimedReference() = default;
  virtual ReferenceSample<double> evaluate(double t) const noexcept = 0;
  virtual double start_time() const noexcept = 0;
};

struct ControllerCoreConfig {
  sim::ControllerSpec controller{};
  /// kalman | accelerometer | gyro | inclination
  sim::EstimatorKind estimator = sim::EstimatorKind::kalman;
  /// q, R, initial bias, coasting; the initial pitch follows initial_pitch_source.
  KalmanPitchConfig<double> kalman{};
  /// The IMU's calibrated mounting and gyro bias (io::MountingCalibration::correction(), from
  /// lpv_calibrate --fit mounting): every accepted sample, already in the body axes by its tf
  /// mounting, goes through it before any estimator (sim::EstimatorSpec). Identity by default.
  ImuCorrection<double> imu_correction{};
  /// The odometry-aided inclination filter, run beside the others (its geometry: the IMU's
  /// position, the axle height = the wheel radius; its noise).
  InclinationFilterConfig<double> inclination{};
  /// Feed it the odometry's speed at each IMU sample's stamp; false: the plain roll/pitch
  /// filter (lpv_sim --inclination-no-odometry).
  bool inclination_odometry = true;
  InitialPitchSource initial_pitch_source = InitialPitchSource::accel;
  double initial_pitch = 0.0;  ///< [rad], for InitialPitchSource::value
  /// The scenario's reference, time 0 = the first good odometry. Without one the reference is
  /// the TimedReference given to set_timed_reference().
  std::optional<ReferenceTrajectoryConfig<double>> reference;
  double odom_timeout = 0.1;  ///< [s]
  double imu_timeout = 0.1;   ///< [s]
  /// Plausible IMU readings, per axis of the sensor (a typical MEMS IMU's full scale: 16 g and
  /// 2000 deg/s); beyond them a sample is rejected. +infinity disables.
  double accel_range = 16.0 * 9.80665;                        ///< [m/s^2]
  double gyro_range = 2000.0 * 3.14159265358979323846 / 180;  ///< [rad/s]
  ImuSampleTimingConfig<double> imu_timing{};
  Trigger trigger = Trigger::timer;
  bool sync_imu = false;                ///< needs Trigger::odom
  double diagnostic_period = 1.0;       ///< [s] of stamp time
  double out_of_order_warn_hold = 1.0;  ///< [s] of clock time
  /// A stamp up to this far ahead of the clock still counts as fresh [s] (scheduling jitter,
  /// a /clock delivered late); farther ahead it is "stamped ahead of the clock". Not in lockstep
  /// (sync_imu), where the plant's stamps are the clock.
  double clock_tolerance = 0.5;
  /// The step period the command limits assume when the stamps give none (the first step, a
  /// duplicate stamp, a pause longer than odom_timeout) [s]: 1 / control_rate.
  double control_period = 0.01;
  /// Command limits, plausibility gate, end of the reference (command_safety.hpp).
  CommandSafetyConfig safety{};
  /// The limits an untimed path is time-parameterised within (path_timing.hpp; e.g.
  /// path_timing_within(safety.limits, ...)). Its speed_factor is multiplied by the slope hook
  /// slope_speed_factor(theta_hat) of the pitch estimate when the path arrives, unless the
  /// tilt compensation is off.
  PathTimingConfig<double> path_timing{};

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// What can change while the node runs (dynamic_reconfigure, docs/ros.md "Runtime tuning"):
/// the command limits, the Kalman filter's q and R of eq. (25), the tilt mode of eq. (11), and
/// the untimed paths' limits derived from the command limits.
struct RuntimeTuning {
  CommandLimits<double> limits{};
  double kalman_q = 0.01;  ///< eq. (25), > 0
  double kalman_r = 0.0;   ///< eq. (25) [rad^2], > 0
  TiltCompensationMode tilt_mode = TiltCompensationMode::feedforward_only;
  PathTimingConfig<double> path_timing{};  ///< for paths that arrive later
};

/// An odometry message as the core needs it. `finite`: every number of the message (pose,
/// orientation, twist) is finite and the quaternion is not zero; pose and pitch are only read
/// then.
struct OdometrySample {
  Stamp stamp = 0;
  bool finite = true;
  Pose2<double> pose{};  ///< x, y [m], yaw psi [rad]
  double pitch = 0.0;    ///< theta = asin(x_b . z_world) [rad], paper sign
  /// twist.linear.x [m/s]: the wheel axle's speed from the encoders, r (w_l + w_r) / 2, for the
  /// inclination filter (its yaw rate comes from the gyro, at the IMU's own stamp).
  double speed = 0.0;
};

/// How an IMU is mounted on the body (base_frame): body axes = rotation * sensor axes.
struct ImuMounting {
  bool known = true;     ///< false: no transform yet, the sample is rejected
  bool aligned = true;   ///< sensor axes = body axes: the sample is used exactly as given
  Matrix3<double> rotation = Matrix3<double>::Identity();  ///< used unless aligned
};

struct StampedImu {
  Stamp stamp = 0;
  ImuSample<double> sample{};  ///< specific force [m/s^2], rate [rad/s] in the sensor's axes
  ImuMounting mounting{};      ///< the sensor's axes to the body's (FLU)
};

/// The fields of lpv_tracker/TrackingStatus.msg, same names and meaning.
struct TrackingStatusData {
  Stamp stamp = 0;  ///< the odometry stamp the step used (the clock's for a watchdog/timer step)
  double e1 = 0, e2 = 0, e3 = 0;
  double x_r = 0, y_r = 0, psi_r = 0, v_r0 = 0, omega_r = 0, reference_time = 0;
  double v_r = 0, p = 0;
  double v_cmd = 0, omega_cmd = 0;
  double pitch = 0, bias = 0, pitch_kf = 0, pitch_accel = 0, pitch_gyro = 0;
  std::uint32_t status = 0;
  bool param_clamped = false, tilt_clamped = false, outside_polytope = false;
  bool odom_stale = false, imu_stale = false, input_invalid = false;
  bool reference_finished = false, no_reference = false;
  std::uint64_t step = 0;                   ///< control steps so far, this one included
  std::uint64_t diagnostics_published = 0;  ///< diagnostics so far, this step's included
  bool command_limited = false;          ///< a command limit bound (status bits 8, 16, 32)
  bool pose_jump = false;                ///< the pose-jump gate is latched: stopping
  bool tracking_error_exceeded = false;  ///< |e| beyond max_tracking_error: stopping
  bool reference_end_stop = false;       ///< the reference ended (on_reference_end stop)
  bool cmd_published = true;             ///< false: quiet after the end, no cmd_vel
  bool stamp_zero = false;               ///< the latest odometry or IMU message had stamp 0
  std::uint64_t imu_out_of_range = 0;       ///< IMU samples rejected beyond the ranges, so far
  std::uint64_t imu_mounting_unknown = 0;   ///< IMU samples rejected: mounting unknown, so far
  std::uint64_t paths_rejected = 0;         ///< planner paths rejected so far
  std::uint64_t imu_time_resets = 0;  ///< IMU samples stamped before the previous one (time
                                      ///< went back: the estimators reset), so far
};

/// diagnostic_msgs/DiagnosticStatus levels.
enum class DiagnosticLevel : std::uint8_t { ok = 0, warn = 1, error = 2 };

/// "lpv_tracker_controller: inputs".
struct InputsDiagnostic {
  DiagnosticLevel level = DiagnosticLevel::ok;
  const char* message = "";
  double odom_age = 0, imu_age = 0;  ///< [s] (infinite before the first message)
  std::uint64_t invalid_odom = 0, invalid_imu = 0, zero_commands = 0, imu_gaps = 0;
  std::uint64_t odom_out_of_order = 0, imu_out_of_order = 0;  ///< dropped
  std::uint64_t zero_stamps = 0;  ///< odometry and IMU messages stamped 0: ignored
  std::uint64_t imu_out_of_range = 0, imu_mounting_unknown = 0;  ///< rejected
  std::uint64_t paths_rejected = 0;
  std::uint64_t imu_time_resets = 0;  ///< estimator resets on IMU time going backwards
  const char* path_error = "";  ///< why the latest path was rejected ("" if none was)
};

/// "lpv_tracker_controller: control".
struct ControlDiagnostic {
  DiagnosticLevel level = DiagnosticLevel::ok;
  const char* message = "";
  std::uint64_t param_clamped = 0, tilt_clamped = 0, outside_polytope = 0, steps = 0;
  std::uint64_t limited = 0, gate_stops = 0;  ///< steps with a limit bound / stopped by the gate
  double jump_distance = 0;                   ///< [m] of the jump that latched the gate
};

/// How the inputs diagnostic changed with a published diagnostics message, for a log line.
enum class InputsTransition { none, to_error, recovered };

/// One control step, to publish in this order: cmd, diagnostics (if publish_diagnostics),
/// status (its diagnostics_published counts this step's).
struct ControlStep {
  Command<double> cmd{};  ///< zero unless the controller ran on good input (within the limits)
  bool publish_cmd = true;  ///< false: quiet after the end of the reference (no cmd_vel)
  double reference_s = 0.0;  ///< [m] arc length of the step's reference sample (progress)
  bool halted = false;       ///< stopping on request (halt(): a goal canceled or aborted)
  TrackingStatusData status{};
  bool publish_diagnostics = false;
  InputsDiagnostic inputs{};    ///< valid when publish_diagnostics
  ControlDiagnostic control{};  ///< valid when publish_diagnostics
  InputsTransition transition = InputsTransition::none;
};

enum class InputVerdict {
  used,          ///< taken (also a timer tick or sync stamps)
  invalid,       ///< non-finite: recorded as such (zero command)
  out_of_order,  ///< older than the newest of its topic: dropped
  waiting,       ///< an IMU sample before the estimators exist (initial pitch from odometry)
  out_of_range,  ///< an IMU sample beyond accel_range / gyro_range: rejected, counted
  zero_stamp,    ///< stamped 0 (header.stamp unset): ignored, counted
  no_mounting,   ///< an IMU sample whose mounting is unknown: rejected, counted
};

/// The answer to one input: what became of it, and the control step it triggered, if any
/// (valid until the next call).
struct Reaction {
  InputVerdict input = InputVerdict::used;
  double behind = 0.0;  ///< out_of_order: how much older than the newest [s]
  const ControlStep* step = nullptr;
};

class ControllerCore {
 public:
  /// Validates config (std::invalid_argument) and builds the controller, the reference and,
  /// unless the initial pitch comes from the odometry, the estimators.
  explicit ControllerCore(ControllerCoreConfig config);
  ~ControllerCore();
  ControllerCore(const ControllerCore&) = delete;
  ControllerCore& operator=(const ControllerCore&) = delete;

  /// `now` is the clock (ros::Time::now()) at the call.
  Reaction on_odometry(const OdometrySample& m, Stamp now);
  Reaction on_imu(const StampedImu& m, Stamp now);
  /// The plant's truth of instant `state_stamp`, whose newest IMU sample is stamped imu_stamp.
  Reaction on_plant_truth(Stamp state_stamp, Stamp imu_stamp, Stamp now);
  Reaction on_timer(Stamp now);

  /// Replaces the timed reference (used when the config has no scenario reference).
  void set_timed_reference(std::shared_ptr<const TimedReference> reference);
  /// A planner's path (poses in the odometry frame, stamps in seconds(), NaN for none) at clock
  /// `now`: built by make_path_reference (an untimed one within config().path_timing, starting
  /// at the first control step with fresh odometry) and validated completely, then it replaces the timed reference; the new path, or
  /// nullptr when rejected (its error, see reject_path: the current reference stays).
  const PathReference* offer_path(std::vector<TimedPose> poses, Stamp now);
  /// How a FollowPath goal's path is taken (the topic's path: the defaults).
  struct PathOffer {
    ReferenceEnd end = ReferenceEnd::stop;  ///< how its end is handled
    double start_time = NAN;  ///< [s] where an untimed path starts (NaN: seconds(now))
    double speed_scale = 1.0;  ///< an untimed path's velocity bound times this, in (0, 1]
    double max_speed = 0.0;    ///< [m/s] an untimed path's velocity bound at most this (0: none)
  };
  /// The same, taken as `offer` says. An accepted path also replaces the scenario's reference.
  const PathReference* offer_path(std::vector<TimedPose> poses, Stamp now,
                                  const PathOffer& offer);
  /// Stop at the command limits (target zero; quiet once stopped, as at the end of the
  /// reference with `stop`) until the next accepted path.
  void halt() noexcept { safety_.halt(); }
  /// The command limits, gate and end rule in force, and how this reference's end is handled.
  const CommandSafetyConfig& command_safety() const noexcept { return safety_.config(); }
  ReferenceEnd reference_end() const noexcept { return safety_.reference_end(); }
  /// A path the adapter could not convert (e.g. no transform): counted, the inputs diagnostic
  /// says why (WARN for out_of_order_warn_hold; ERROR while there is no reference at all).
  void reject_path(const std::string& why, Stamp now);
  /// A reference to follow: the scenario's or a timed one.
  bool has_reference() const noexcept { return reference_ || timed_; }
  /// Why the latest path was rejected ("" if none was).
  const std::string& path_error() const noexcept { return path_error_; }
  /// Seconds since the first stamp the core saw; the first call fixes that origin.
  double seconds(Stamp t) noexcept;
  /// Where a new path starts [s, as seconds()]: the newest odometry's time (the robot's own)
  /// when it is within odom_timeout of the clock `now`, else the clock's; in lockstep
  /// (sync_imu) always the newest odometry's (the plant's stamps are the clock there, /clock
  /// itself may arrive late).
  double path_start_time(Stamp now) noexcept;

  const ControllerCoreConfig& config() const noexcept { return cfg_; }
  /// The tuning in force.
  RuntimeTuning tuning() const;
  /// Applies `t` from the next control step on, all of it or nothing: "" when applied, else
  /// why not, naming the field as the tuning server does ("linear_max_velocity: must be
  /// finite and > 0", "kalman_r: ...") with the previous tuning kept. The controller's,
  /// estimators', limiter's and gate's state carry on.
  std::string retune(const RuntimeTuning& t);
  const TrackingController<double>& controller() const noexcept { return *controller_; }
  /// The scenario's reference, or nullptr.
  const ReferenceTrajectory<double>* reference() const noexcept {
    return reference_ ? &*reference_ : nullptr;
  }
  /// The estimators (nullptr until built).
  const sim::Estimators* estimators() const noexcept {
    return estimators_ ? &*estimators_ : nullptr;
  }
  std::uint64_t steps() const noexcept { return steps_; }

 private:
  void build_estimators(double pitch0);
  PathTimingConfig<double> path_timing_now() const;
  Reaction try_control_on_odom(InputVerdict verdict);
  const ControlStep& control(double t_now, Stamp stamp);
  void fill_status(const ControlResult<double>& u, const ReferenceSample<double>& ref, double tr);
  void update_diagnostics(double odom_age, double imu_age, bool odom_stale, bool imu_stale,
                          bool zero, const ControlResult<double>& u, Stamp stamp);
  InputsDiagnostic inputs_level(double odom_age, double imu_age, bool odom_stale, bool imu_stale,
                                bool zero) const noexcept;
  ControlDiagnostic control_level(const ControlResult<double>& u) const noexcept;
  bool recent(std::uint64_t count, Stamp last) const noexcept;
  bool reject_zero_stamp(Stamp stamp, Stamp now) noexcept;
  double step_dt(double t_now) noexcept;
  void apply_safety(const ControlResult<double>& u, const ReferenceSample<double>& ref,
                    double t_now);
  bool in_range(const ImuSample<double>& s) const noexcept;
  const char* imu_stale_message(double imu_age) const noexcept;

  ControllerCoreConfig cfg_;
  std::unique_ptr<TrackingController<double>> controller_;
  CommandSafety safety_;
  SafetyStep safety_step_{};
  double last_step_t_ = 0;
  bool have_step_t_ = false;
  std::uint64_t limited_ = 0, gate_stops_ = 0, zero_stamps_ = 0;
  Stamp last_zero_stamp_ = 0;  ///< clock stamp
  bool odom_stamp_zero_ = false, imu_stamp_zero_ = false;  ///< the newest message's
  std::optional<ReferenceTrajectory<double>> reference_;
  std::shared_ptr<const TimedReference> timed_;
  std::shared_ptr<PathTimedReference> unanchored_;  ///< an untimed path before its first step
  std::optional<sim::Estimators> estimators_;
  ImuSampleTiming<double> imu_timing_;
  OdometrySpeedHistory speeds_;  ///< the odometry's speeds, for the inclination filter
  ControlStep out_{};

  // the latest inputs
  Pose2<double> pose_{};
  Stamp origin_ = 0, odom_stamp_ = 0, now_ = 0;
  bool have_origin_ = false, have_odom_ = false, have_imu_ = false, have_ref_start_ = false;
  bool odom_invalid_ = false, imu_invalid_ = false, pending_ = false;
  bool have_good_pose_ = false;   ///< pose_ holds a finite odometry pose
  Stamp sync_stamp_ = 0, sync_imu_stamp_ = 0;  ///< the latest plant truth's stamps
  Stamp last_imu_stamp_ = 0;      ///< of the newest IMU message received (any)
  double odom_t_ = 0, imu_t_ = 0, ref_t0_ = 0;
  double imu_newest_t_ = 0;       ///< stamp of the newest finite IMU sample accepted [s]
  bool have_imu_newest_ = false;

  // counters and diagnostics state
  std::uint64_t steps_ = 0, invalid_odom_ = 0, invalid_imu_ = 0, zero_commands_ = 0;
  std::uint64_t param_clamped_ = 0, tilt_clamped_ = 0, outside_ = 0;
  std::uint64_t diagnostics_published_ = 0;
  std::uint64_t odom_out_of_order_ = 0, imu_out_of_order_ = 0;
  Stamp last_odom_out_of_order_ = 0, last_imu_out_of_order_ = 0;  ///< clock stamps
  std::uint64_t imu_out_of_range_ = 0, imu_mounting_unknown_ = 0, paths_rejected_ = 0;
  Stamp last_imu_out_of_range_ = 0, last_imu_mounting_unknown_ = 0, last_path_rejected_ = 0;
  std::string path_error_;
  InputVerdict imu_last_verdict_ = InputVerdict::used;  ///< of the newest IMU message
  Stamp last_diag_ = 0;
  bool have_diag_ = false;
  DiagnosticLevel published_in_level_ = DiagnosticLevel::ok;
  DiagnosticLevel published_ct_level_ = DiagnosticLevel::ok;
  const char* published_in_msg_ = "";
  const char* published_ct_msg_ = "";
  std::uint64_t published_paths_rejected_ = 0;
  DiagnosticLevel logged_in_level_ = DiagnosticLevel::ok;
};

}  // namespace node
}  // namespace lpv_tracker
