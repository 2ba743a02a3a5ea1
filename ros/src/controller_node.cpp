// lpv_tracker_controller: the trajectory-tracking controller as a ROS 1 node. A thin adapter
// over the ROS-free controller core (lpv_tracker/node/controller_core.hpp), which holds every
// decision (freshness, ordering, coasting, triggering, diagnostic levels) and is built through
// the wiring layer (lpv_tracker/sim/wiring.hpp) as lpv_sim is. This file reads the parameters,
// converts messages (conversions.hpp) and publishes.
//
//   subscribes  odom (nav_msgs/Odometry), imu/data_raw (sensor_msgs/Imu)        TCP_NODELAY
//               plant_truth (lpv_tracker/PlantTruth), with sync_imu
//               ~reference_topic (nav_msgs/Path, timed or untimed), when set
//   action      follow_path (lpv_tracker/FollowPath: a path, progress feedback, preempt and
//               cancel; follow_path_server.hpp over the core's FollowPathGoals)
//   publishes   cmd_vel (geometry_msgs/Twist), tracking_status (lpv_tracker/TrackingStatus),
//               reference_path (nav_msgs/Path, latched), diagnostics (diagnostic_msgs)
//   reconfigure ~tuning (dynamic_reconfigure, ros/cfg/Controller.cfg): command limits, Kalman
//               q and R, tilt mode; applied between control steps (ControllerCore::retune) or
//               refused with the previous values kept and ~tuning's last_rejection saying why
//
// Stale (older than the timeouts) or non-finite input gives a zero cmd_vel and an ERROR
// diagnostic; control resumes when good input returns. An IMU sample beyond ~accel_range /
// ~gyro_range, or of an unknown mounting, is rejected (counted, WARN). Frames (frames.hpp): a
// path is transformed into ~odom_frame or rejected, the IMU rotated into ~base_frame. Every
// command goes through the core's command limits, pose-jump / tracking-error gate and
// end-of-reference rule (stop, then no cmd_vel; or hold): docs/ros.md. All parameters:
// Params::read().
//
// Diagnostics are filled with diagnostic_updater's DiagnosticStatusWrapper but published here,
// not by diagnostic_updater::Updater: the lockstep recorder needs them on the relative topic
// `diagnostics`, with the node's queue_size, stamped with the step, at most one per step and
// before that step's tracking_status (whose diagnostics_published counts them).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <diagnostic_updater/DiagnosticStatusWrapper.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/Twist.h>
#include <lpv_tracker/ControllerConfig.h>
#include <lpv_tracker/PlantTruth.h>
#include <lpv_tracker/TrackingStatus.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "conversions.hpp"
#include "follow_path_server.hpp"
#include "frames.hpp"
#include "lpv_tracker/io/calibration_file.hpp"
#include "lpv_tracker/io/reference_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/node/controller_core.hpp"
#include "lpv_tracker/sim/wiring.hpp"
#include "lpv_tracker/node/path_reference.hpp"
#include "path_timing_params.hpp"
#include "ros_params.hpp"
#include "safety_params.hpp"

namespace lt = lpv_tracker;
using lt::ros_layer::ParamError;
using lt::ros_layer::require;
using lt::ros_layer::require_positive;

namespace {

constexpr double kPi = 3.14159265358979323846;
/// The inputs diagnostic stays WARN this long after an out-of-order odometry / IMU message [s].
constexpr double kOutOfOrderWarnHold = 1.0;

/// Every parameter of the node, with its default (docs/ros.md, "lpv_tracker_controller").
struct Params {
  std::string controller = "lpv";  ///< lpv | nonlinear | linear
  std::string gains;           ///< empty: config/gains/paper.yaml (linear: linear.yaml)
  std::string polytope_gains;  ///< empty: config/gains/paper.yaml
  bool allow_unverified_gains = false;
  double nonlinear_g = 40.0;              ///< [1/m^2]
  double nonlinear_zeta = 0.6;            ///< [-]
  std::string tilt_mode = "feedforward";  ///< feedforward | whole | off
  double max_tilt_deg = 60.0;             ///< clamp of |theta_hat| in eq. (11) [deg]
  std::string estimator = "kf";           ///< kf | accel | gyro | inclination
  /// The inclination filter without the odometry's speed (lpv_sim --inclination-no-odometry)
  bool inclination_no_odometry = false;
  /// lpv_calibrate's file: mounting and gyro bias applied to every IMU sample; q, R, initial
  /// bias unless ~kalman_q / ~kalman_r / ~kalman_initial_bias are set (lpv_sim --calibration)
  std::string calibration;
  bool kalman_q_set = false, kalman_r_set = false, kalman_initial_bias_set = false;
  /// omega sent as the body z rate psi' cos(theta_hat) / cos(phi_hat) (lpv_sim --body-rate)
  bool body_rate = false;
  double kalman_q = 0.01;                 ///< eq. (25)
  double kalman_r = 0.0;  ///< eq. (25) [rad^2]; 0 = (accel_noise_std / g)^2 of the scenario
  double kalman_initial_bias = 0.0;            ///< [rad/s], paper sign
  std::string initial_pitch_source = "accel";  ///< odom | accel | value
  double initial_pitch = 0.0;                  ///< [rad] for initial_pitch_source = value
  std::string scenario;                        ///< scenario file holding the reference
  std::string reference_file;  ///< or a reference-only file (io/reference_file.hpp)
  std::string reference_topic;          ///< nav_msgs/Path topic of a timed reference (replaces it)
  double odom_timeout = 0.1;            ///< [s]
  double imu_timeout = 0.1;             ///< [s]
  /// Plausible IMU readings per sensor axis (a typical MEMS IMU's full scale: 16 g, 2000 deg/s)
  double accel_range = 16.0 * 9.80665;  ///< [m/s^2]
  double gyro_range = 2000.0 * kPi / 180.0;  ///< [rad/s]
  double imu_gap_timeout = 0.05;        ///< [s] IMU dropout: coasted through (ImuSampleTiming)
  double imu_gap_pitch_rate_std = 0.5;  ///< [rad/s] unmeasured pitch rate while coasting
  double control_rate = 100.0;    ///< [Hz]: timer rate (trigger timer) or watchdog rate (odom)
  std::string trigger = "timer";  ///< timer | odom
  /// trigger odom, simulation: wait until the newest IMU sample that plant_truth of the
  /// odometry's stamp reports (imu_stamp) is in (deterministic lockstep).
  bool sync_imu = false;
  double diagnostic_period = 1.0;  ///< [s]
  std::string odom_frame = "odom";     ///< of odometry, paths (transformed into it), status
  std::string base_frame = "base_link";  ///< the body: the IMU's mounting is looked up from it
  std::string imu_frame = "imu_link";    ///< the IMU's frame when a message's frame_id is empty
  double tf_timeout = 2.0;  ///< [s] of wall time at start waiting for base_frame <- imu_frame
  double path_resolution = 0.05;  ///< reference_path sample spacing [s]
  double feedback_period = 0.1;   ///< [s] of stamp time between follow_path feedbacks (0: all)
  /// Outgoing queue of the publishers [messages]: small on a robot (a late cmd_vel is a wrong
  /// one); sim.launch makes it deep so that rosbag keeps up with lockstep.
  int queue_size = 10;
  /// Command limits (~linear/x/..., ~angular/z/...), plausibility gate, end of the reference,
  /// clock tolerance (safety_params.hpp).
  lt::ros_layer::SafetyParams safety;
  /// Limits of untimed paths' time-parameterisation (~path_*, path_timing_params.hpp).
  lt::ros_layer::PathTimingParams path_timing;

  static Params read(const ros::NodeHandle& pnh) {
    lt::ros_layer::ParamReader r(pnh);
    Params p;
    r.get_choice("controller", p.controller, {"lpv", "nonlinear", "linear"});
    r.get("gains", p.gains);
    r.get("polytope_gains", p.polytope_gains);
    r.get("allow_unverified_gains", p.allow_unverified_gains);
    r.get("nonlinear_g", p.nonlinear_g);
    r.get("nonlinear_zeta", p.nonlinear_zeta);
    r.get_choice("tilt_mode", p.tilt_mode, {"feedforward", "whole", "off"});
    r.get("max_tilt_deg", p.max_tilt_deg);
    r.get_choice("estimator", p.estimator, {"kf", "accel", "gyro", "inclination"});
    r.get("inclination_no_odometry", p.inclination_no_odometry);
    r.get("calibration", p.calibration);
    r.get("body_rate", p.body_rate);
    r.get("kalman_q", p.kalman_q);
    r.get("kalman_r", p.kalman_r);
    r.get("kalman_initial_bias", p.kalman_initial_bias);
    p.kalman_q_set = pnh.hasParam("kalman_q");  // explicit values win over ~calibration's
    p.kalman_r_set = pnh.hasParam("kalman_r");
    p.kalman_initial_bias_set = pnh.hasParam("kalman_initial_bias");
    r.get_choice("initial_pitch_source", p.initial_pitch_source, {"odom", "accel", "value"});
    r.get("initial_pitch", p.initial_pitch);
    r.get("scenario", p.scenario);
    r.get("reference_file", p.reference_file);
    r.get("reference_topic", p.reference_topic);
    r.get("odom_timeout", p.odom_timeout);
    r.get("imu_timeout", p.imu_timeout);
    r.get("accel_range", p.accel_range);
    r.get("gyro_range", p.gyro_range);
    r.get("imu_gap_timeout", p.imu_gap_timeout);
    r.get("imu_gap_pitch_rate_std", p.imu_gap_pitch_rate_std);
    r.get("control_rate", p.control_rate);
    r.get_choice("trigger", p.trigger, {"timer", "odom"});
    r.get("sync_imu", p.sync_imu);
    r.get("diagnostic_period", p.diagnostic_period);
    r.get("odom_frame", p.odom_frame);
    r.get("base_frame", p.base_frame);
    r.get("imu_frame", p.imu_frame);
    r.get("tf_timeout", p.tf_timeout);
    r.get("path_resolution", p.path_resolution);
    r.get("feedback_period", p.feedback_period);
    r.get("queue_size", p.queue_size);
    p.safety.read(r);
    p.path_timing.read(r);
    r.owned_elsewhere("tuning");  // the dynamic_reconfigure server's (start_tuning_server)
    r.reject_unknown();
    p.validate();
    return p;
  }

  void validate() const {
    require_positive(nonlinear_g, "nonlinear_g", "[1/m^2]");
    require_positive(nonlinear_zeta, "nonlinear_zeta", "");
    require(std::isfinite(max_tilt_deg) && max_tilt_deg > 0.0 && max_tilt_deg < 90.0,
            "max_tilt_deg", "must be in (0, 90) [deg]");
    require_positive(kalman_q, "kalman_q", "");
    require(std::isfinite(kalman_r) && kalman_r >= 0.0, "kalman_r",
            "must be finite and >= 0 [rad^2] (0: from the scenario's IMU noise)");
    require(std::isfinite(kalman_initial_bias), "kalman_initial_bias", "must be finite [rad/s]");
    require(std::isfinite(initial_pitch) && std::abs(initial_pitch) < kPi / 2, "initial_pitch",
            "must be finite and within (-pi/2, pi/2) [rad]");
    require(!scenario.empty() || !reference_file.empty() || !reference_topic.empty(), "scenario",
            "is required (the scenario file of the reference) unless ~reference_file or "
            "~reference_topic is set");
    require(scenario.empty() || reference_file.empty(), "reference_file",
            "must not be set with ~scenario (which holds a reference already)");
    require_positive(odom_timeout, "odom_timeout", "[s]");
    require_positive(imu_timeout, "imu_timeout", "[s]");
    require_positive(accel_range, "accel_range", "[m/s^2]");
    require_positive(gyro_range, "gyro_range", "[rad/s]");
    require_positive(imu_gap_timeout, "imu_gap_timeout", "[s]");
    require(std::isfinite(imu_gap_pitch_rate_std) && imu_gap_pitch_rate_std >= 0.0,
            "imu_gap_pitch_rate_std", "must be finite and >= 0 [rad/s]");
    require(std::isfinite(control_rate) && control_rate > 0.0 && control_rate <= 2000.0,
            "control_rate", "must be in (0, 2000] [Hz]");
    require(!sync_imu || trigger == "odom", "sync_imu", "needs trigger = odom");
    require_positive(diagnostic_period, "diagnostic_period", "[s]");
    require(!odom_frame.empty(), "odom_frame", "must not be empty");
    require(!base_frame.empty(), "base_frame", "must not be empty");
    require(!imu_frame.empty(), "imu_frame", "must not be empty");
    require(std::isfinite(tf_timeout) && tf_timeout >= 0.0, "tf_timeout",
            "must be finite and >= 0 [s]");
    require_positive(path_resolution, "path_resolution", "[s]");
    require(std::isfinite(feedback_period) && feedback_period >= 0.0, "feedback_period",
            "must be finite and >= 0 [s] (0: every control step)");
    require(queue_size >= 1, "queue_size", "must be >= 1");
  }
};

lt::io::Scenario load_scenario(const Params& p) {
  lt::io::Scenario scenario;
  if (p.scenario.empty()) return scenario;
  try {
    return lt::io::load_scenario_file(p.scenario);
  } catch (const std::exception& e) {
    throw ParamError("scenario", e.what());
  }
}

/// ~calibration (lpv_calibrate's file, as lpv_sim --calibration): the mounting rotation and
/// gyro bias, applied to every IMU sample by the estimators; its Kalman q, R and initial bias
/// unless given as parameters. ParamError("calibration", "FILE: KEY: reason") for a bad file.
void apply_calibration(const Params& p, lt::node::ControllerCoreConfig& c) {
  if (p.calibration.empty()) return;
  lt::io::CalibrationFile cal;
  try {
    cal = lt::io::load_calibration_file(p.calibration);
  } catch (const std::exception& e) {
    throw ParamError("calibration", e.what());
  }
  if (cal.mounting) c.imu_correction = cal.mounting->correction();
  const lt::KalmanPitchConfig<double> k = cal.apply_to(c.kalman);
  if (!p.kalman_q_set) c.kalman.q = k.q;
  if (!p.kalman_r_set) c.kalman.r = k.r;
  if (!p.kalman_initial_bias_set) c.kalman.initial_bias = k.initial_bias;
}

/// The core's configuration: every name parsed into its enum here, once; the files loaded
/// through the wiring layer (default gain files, polytope, K1 = 0 for linear, R rule).
lt::node::ControllerCoreConfig core_config(const Params& p) {
  using lt::node::InitialPitchSource;
  const lt::io::Scenario scenario = load_scenario(p);
  lt::node::ControllerCoreConfig c;
  try {
    lt::sim::ControllerChoice choice;
    choice.kind = lt::sim::parse_controller_kind(p.controller);
    choice.gains = p.gains;
    choice.polytope_gains = p.polytope_gains;
    choice.allow_unverified_gains = p.allow_unverified_gains;
    choice.nonlinear.g = p.nonlinear_g;
    choice.nonlinear.zeta = p.nonlinear_zeta;
    choice.tilt.mode = lt::sim::parse_tilt_mode(p.tilt_mode);
    choice.tilt.max_tilt = p.max_tilt_deg * kPi / 180.0;
    choice.tilt.body_rate = p.body_rate;  // a slope gain file must match (SpecError "gains")
    c.controller = lt::sim::load_controller_spec(choice);
    c.estimator = lt::sim::parse_estimator_kind(p.estimator);
    // The IMU period until a regular spacing is seen: the scenario's, or 100 Hz.
    c.imu_timing = lt::sim::imu_timing_config(
        p.imu_gap_timeout, p.scenario.empty() ? 0.01 : 1.0 / scenario.imu.rate_hz);
  } catch (const lt::sim::SpecError& e) {
    throw ParamError(e.option(), e.what());
  }
  c.kalman.q = p.kalman_q;
  // eq. (25): R from the scenario's accelerometer noise unless given (as lpv_sim)
  const double sigma_a = scenario.imu.accel_noise_std;
  c.kalman.r = p.kalman_r > 0.0     ? p.kalman_r
               : p.scenario.empty() ? lt::KalmanPitchConfig<double>{}.r
                                    : lt::sim::kalman_r_from_accel_noise(sigma_a);
  c.kalman.initial_bias = p.kalman_initial_bias;
  c.kalman.coast_pitch_rate_std = p.imu_gap_pitch_rate_std;
  apply_calibration(p, c);
  // The inclination filter: the scenario's robot geometry and IMU noise (as lpv_sim), else
  // the defaults (the default robot's).
  if (!p.scenario.empty()) {
    c.inclination.imu_position = scenario.imu.position;
    c.inclination.axle_height = scenario.robot.wheel_radius;
    c.inclination.accel_noise_std = scenario.imu.accel_noise_std;
  }
  c.inclination_odometry = !p.inclination_no_odometry;
  c.initial_pitch_source = p.initial_pitch_source == "odom"    ? InitialPitchSource::odom
                           : p.initial_pitch_source == "value" ? InitialPitchSource::value
                                                               : InitialPitchSource::accel;
  c.initial_pitch = p.initial_pitch;
  if (!p.scenario.empty() && p.reference_topic.empty()) c.reference = scenario.reference;
  if (!p.reference_file.empty() && p.reference_topic.empty()) {
    try {
      c.reference = lt::io::load_reference_file(p.reference_file);
    } catch (const std::exception& e) {
      throw ParamError("reference_file", e.what());
    }
  }
  c.odom_timeout = p.odom_timeout;
  c.imu_timeout = p.imu_timeout;
  c.accel_range = p.accel_range;
  c.gyro_range = p.gyro_range;
  c.trigger = p.trigger == "odom" ? lt::node::Trigger::odom : lt::node::Trigger::timer;
  c.sync_imu = p.sync_imu;
  c.diagnostic_period = p.diagnostic_period;
  c.out_of_order_warn_hold = kOutOfOrderWarnHold;
  c.clock_tolerance = p.safety.clock_tolerance;
  c.control_period = 1.0 / p.control_rate;
  c.safety = p.safety.config();
  c.path_timing = p.path_timing.config(c.safety.limits);
  return c;
}

class ControllerNode {
 public:
  ControllerNode(ros::NodeHandle& nh, const ros::NodeHandle& pnh)
      : p_(Params::read(pnh)),
        core_(core_config(p_)),
        tf_listener_(tf_),
        mountings_(tf_, p_.base_frame, p_.imu_frame) {
    // The IMU's mounting before its first sample (a static transform, e.g. the plant's or a
    // robot_state_publisher's); without it samples are rejected until tf has it.
    std::string tf_error;
    if (!mountings_.wait_for_default(ros::WallDuration(p_.tf_timeout), &tf_error))
      ROS_WARN("lpv_tracker_controller: %s (after %.1f s): IMU samples rejected until it comes",
               tf_error.c_str(), p_.tf_timeout);
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", p_.queue_size);
    status_pub_ = nh.advertise<lpv_tracker::TrackingStatus>("tracking_status", p_.queue_size);
    path_pub_ = nh.advertise<nav_msgs::Path>("reference_path", 1, /*latch=*/true);
    diag_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("diagnostics", p_.queue_size);
    odom_sub_ = nh.subscribe("odom", 10, &ControllerNode::on_odom, this, hints);
    imu_sub_ = nh.subscribe("imu/data_raw", 50, &ControllerNode::on_imu, this, hints);
    if (!p_.reference_topic.empty())
      path_sub_ = nh.subscribe(p_.reference_topic, 2, &ControllerNode::on_path, this);
    if (p_.sync_imu)
      truth_sub_ = nh.subscribe("plant_truth", 10, &ControllerNode::on_truth, this, hints);
    timer_ = nh.createTimer(ros::Duration(1.0 / p_.control_rate), &ControllerNode::on_timer, this);
    start_action_server(nh);
    start_tuning_server();
    init_messages();
    if (core_.reference()) publish_path();
    const std::string source = !core_.reference()          ? "topic " + path_sub_.getTopic()
                               : p_.reference_file.empty() ? p_.scenario
                                                           : p_.reference_file;
    ROS_INFO(
        "lpv_tracker_controller: %s controller, estimator %s%s, tilt %s%s, trigger %s%s, "
        "reference %s%s%s",
        p_.controller.c_str(), p_.estimator.c_str(),
        p_.estimator == "inclination" && p_.inclination_no_odometry ? " (no odometry)" : "",
        p_.tilt_mode.c_str(), p_.body_rate ? ", body rate" : "", p_.trigger.c_str(),
        p_.sync_imu ? " (IMU-synchronised)" : "", source.c_str(),
        p_.calibration.empty() ? "" : ", calibration ", p_.calibration.c_str());
  }

 private:
  static lt::node::Stamp now() { return lt::ros_layer::to_stamp(ros::Time::now()); }

  /// The follow_path action: a goal's path, as taken, is published on reference_path.
  void start_action_server(ros::NodeHandle& nh) {
    action_ = std::make_unique<lt::ros_layer::FollowPathServer>(
        nh, core_, tf_, p_.odom_frame, p_.feedback_period,
        [this](const nav_msgs::Path& m, const lt::node::PathReference& taken) {
          publish_path(m, taken);
        });
  }

  using TuningConfig = lpv_tracker::ControllerConfig;

  /// ~tuning, started at the values in force (the ~ parameters'), then every change through
  /// on_tuning. Its service runs on the node's one spinner thread: between control steps.
  void start_tuning_server() {
    tuning_ = std::make_unique<dynamic_reconfigure::Server<TuningConfig>>(
        tuning_mutex_, ros::NodeHandle("~tuning"));
    tuning_->updateConfig(to_tuning_config(core_.tuning(), ""));
    tuning_->setCallback([this](TuningConfig& c, std::uint32_t) { on_tuning(c); });
  }

  static TuningConfig to_tuning_config(const lt::node::RuntimeTuning& t,
                                       const std::string& rejection) {
    TuningConfig c;
    const lt::AxisLimits<double>& l = t.limits.linear;
    const lt::AxisLimits<double>& a = t.limits.angular;
    c.linear_has_velocity_limits = l.has_velocity_limits;
    c.linear_max_velocity = l.max_velocity;
    c.linear_min_velocity = l.min_velocity;
    c.linear_has_acceleration_limits = l.has_acceleration_limits;
    c.linear_max_acceleration = l.max_acceleration;
    c.linear_min_acceleration = l.min_acceleration;
    c.angular_has_velocity_limits = a.has_velocity_limits;
    c.angular_max_velocity = a.max_velocity;
    c.angular_min_velocity = a.min_velocity;
    c.angular_has_acceleration_limits = a.has_acceleration_limits;
    c.angular_max_acceleration = a.max_acceleration;
    c.angular_min_acceleration = a.min_acceleration;
    c.kalman_q = t.kalman_q;
    c.kalman_r = t.kalman_r;
    c.tilt_mode = lt::sim::to_string(t.tilt_mode);
    c.last_rejection = rejection;
    return c;
  }

  /// A requested change: applied as a whole, or refused (c reset to the values in force, with
  /// last_rejection naming the field: the client's answer).
  void on_tuning(TuningConfig& c) {
    lt::node::RuntimeTuning t = core_.tuning();
    lt::AxisLimits<double>& l = t.limits.linear;
    lt::AxisLimits<double>& a = t.limits.angular;
    l.has_velocity_limits = c.linear_has_velocity_limits;
    l.max_velocity = c.linear_max_velocity;
    l.min_velocity = c.linear_min_velocity;
    l.has_acceleration_limits = c.linear_has_acceleration_limits;
    l.max_acceleration = c.linear_max_acceleration;
    l.min_acceleration = c.linear_min_acceleration;
    a.has_velocity_limits = c.angular_has_velocity_limits;
    a.max_velocity = c.angular_max_velocity;
    a.min_velocity = c.angular_min_velocity;
    a.has_acceleration_limits = c.angular_has_acceleration_limits;
    a.max_acceleration = c.angular_max_acceleration;
    a.min_acceleration = c.angular_min_acceleration;
    t.kalman_q = c.kalman_q;
    t.kalman_r = c.kalman_r;
    std::string why;
    try {
      t.tilt_mode = lt::sim::parse_tilt_mode(c.tilt_mode);
    } catch (const lt::sim::SpecError& e) {
      why = std::string("tilt_mode: ") + e.what();
    }
    try {  // untimed paths within the new limits, as at start
      t.path_timing = p_.path_timing.config(t.limits);
    } catch (const std::invalid_argument&) {  // invalid limits: retune names the field
    }
    if (why.empty()) why = core_.retune(t);
    if (!why.empty()) {
      ROS_ERROR("lpv_tracker_controller: ~tuning change refused, previous values kept: %s",
                why.c_str());
      c = to_tuning_config(core_.tuning(), why);
      return;
    }
    c.last_rejection = "";
    ROS_INFO("lpv_tracker_controller: ~tuning applied: |v| <= %g m/s, kalman q %g R %g, tilt %s",
             l.has_velocity_limits ? std::max(l.max_velocity, -l.min_velocity) : INFINITY,
             t.kalman_q, t.kalman_r, c.tilt_mode.c_str());
  }

  void init_messages() {
    status_.header.frame_id = p_.odom_frame;
    inputs_.name = "lpv_tracker_controller: inputs";
    inputs_.hardware_id = ros::this_node::getName();
    control_.name = "lpv_tracker_controller: control";
    control_.hardware_id = inputs_.hardware_id;
    diag_.status.resize(2);
  }

  void publish_path() {
    const lt::ReferenceTrajectory<double>& ref = *core_.reference();
    publish_samples([&ref](double t) { return ref.evaluate(t); }, ref.duration());
  }

  /// A reference evaluate(t) over [0, duration] every path_resolution (and its end), latched on
  /// reference_path.
  template <typename Evaluate>
  void publish_samples(Evaluate evaluate, double duration) {
    nav_msgs::Path path;
    path.header.frame_id = p_.odom_frame;
    path.header.stamp = ros::Time::now();
    for (std::size_t i = 0;; ++i) {
      const double t = std::min(double(i) * p_.path_resolution, duration);
      const lt::ReferenceSample<double> s = evaluate(t);
      geometry_msgs::PoseStamped ps;
      ps.header.frame_id = p_.odom_frame;
      ps.pose.position.x = s.x;
      ps.pose.position.y = s.y;
      ps.pose.orientation = lt::ros_layer::quaternion_from_yaw(s.psi);
      path.poses.push_back(ps);
      if (t >= duration) break;
    }
    path_pub_.publish(path);
  }

  /// A planner's path, in odom_frame: replaces the reference once it is built and valid;
  /// a bad one is rejected naming why (the previous one stays, or the robot stays stopped).
  void on_path(const nav_msgs::Path::ConstPtr& m) {
    const lt::node::PathReference* path = nullptr;
    try {
      path = core_.offer_path(
          lt::ros_layer::path_in_frame(*m, p_.odom_frame, tf_, [this](const ros::Time& s) {
            return s.isZero() ? NAN : core_.seconds(lt::ros_layer::to_stamp(s));
          }),
          now());
    } catch (const std::invalid_argument& e) {  // no frame or transform
      core_.reject_path(e.what(), now());
    }
    if (!path) {
      ROS_ERROR("lpv_tracker_controller: %s rejected (%s): %s", path_sub_.getTopic().c_str(),
                core_.has_reference() ? "following the previous one" : "no earlier one",
                core_.path_error().c_str());
      return;
    }
    publish_path(*m, *path);
    action_->on_topic_path();  // a goal being followed ends (aborted, REPLACED)
    if (path->timed())
      ROS_INFO("lpv_tracker_controller: new reference path, %zu poses over %.2f s",
               m->poses.size(), path->end_time() - path->start_time());
    else
      ROS_INFO("lpv_tracker_controller: new untimed reference path, %zu poses: %.2f m in %.2f s "
               "(%zu corners, %zu tightened)",
               m->poses.size(), path->timing()->length(), path->timing()->duration(),
               path->timing()->smoothed().corners, path->timing()->smoothed().corners_tightened);
  }

  /// The path as taken (`taken`: m's poses in odom_frame), latched on reference_path; an untimed
  /// one as time-parameterised (fillets, headings), every path_resolution.
  void publish_path(const nav_msgs::Path& m, const lt::node::PathReference& taken) {
    if (!taken.timed()) {
      const lt::TimedPath<double>& timing = *taken.timing();
      publish_samples([&timing](double t) { return timing.evaluate(t); }, timing.duration());
      return;
    }
    nav_msgs::Path path = m;
    path.header.frame_id = p_.odom_frame;
    for (std::size_t i = 0; i < path.poses.size(); ++i) {
      geometry_msgs::PoseStamped& ps = path.poses[i];
      const lt::node::TimedPose& tp = taken.poses()[i];
      const std::string& frame =
          ps.header.frame_id.empty() ? m.header.frame_id : ps.header.frame_id;
      if (frame == p_.odom_frame) continue;  // as sent
      ps.header.frame_id = p_.odom_frame;
      ps.pose.position.x = tp.x;
      ps.pose.position.y = tp.y;
      ps.pose.position.z = 0.0;
      ps.pose.orientation = lt::ros_layer::quaternion_from_yaw(tp.psi);
    }
    path_pub_.publish(path);
  }

  // --- inputs: converted, handed to the core, its step published ------------------------------
  void on_odom(const nav_msgs::Odometry::ConstPtr& m) {
    const lt::node::Reaction r = core_.on_odometry(lt::ros_layer::to_sample(*m), now());
    if (r.input == lt::node::InputVerdict::out_of_order)
      ROS_WARN_THROTTLE(1.0,
                        "lpv_tracker_controller: odometry stamped %.3f s before the newest "
                        "one: dropped (out of order)",
                        r.behind);
    if (r.input == lt::node::InputVerdict::zero_stamp)
      ROS_WARN_THROTTLE(1.0, "lpv_tracker_controller: odometry stamped 0 (header.stamp unset): "
                             "ignored");
    publish(r);
  }

  void on_imu(const sensor_msgs::Imu::ConstPtr& m) {
    lt::node::StampedImu sample = lt::ros_layer::to_sample(*m);
    sample.mounting = mountings_.get(m->header.frame_id, &tf_error_);
    const lt::node::Reaction r = core_.on_imu(sample, now());
    if (r.input == lt::node::InputVerdict::out_of_order)
      ROS_WARN_THROTTLE(1.0,
                        "lpv_tracker_controller: IMU sample stamped %.3f s before the newest "
                        "one: dropped (out of order)",
                        r.behind);
    if (r.input == lt::node::InputVerdict::out_of_range)
      ROS_WARN_THROTTLE(1.0,
                        "lpv_tracker_controller: IMU sample beyond ~accel_range %.1f m/s^2 / "
                        "~gyro_range %.2f rad/s: rejected",
                        p_.accel_range, p_.gyro_range);
    if (r.input == lt::node::InputVerdict::no_mounting)
      ROS_WARN_THROTTLE(1.0, "lpv_tracker_controller: %s: IMU sample rejected",
                        tf_error_.c_str());
    publish(r);
  }

  void on_truth(const lpv_tracker::PlantTruth::ConstPtr& m) {
    publish(core_.on_plant_truth(lt::ros_layer::to_stamp(m->header.stamp),
                                 lt::ros_layer::to_stamp(m->imu_stamp), now()));
  }

  void on_timer(const ros::TimerEvent&) { publish(core_.on_timer(now())); }

  /// cmd_vel first, then the diagnostics (when due), then the tracking_status that counts them.
  void publish(const lt::node::Reaction& r) {
    if (!r.step) return;
    const lt::node::ControlStep& step = *r.step;
    cmd_.linear.x = step.cmd.v;
    cmd_.angular.z = step.cmd.omega;
    if (step.publish_cmd) cmd_pub_.publish(cmd_);  // none: quiet after the reference's end
    if (step.publish_diagnostics) publish_diagnostics(step);
    lt::ros_layer::to_msg(step.status, status_);
    status_pub_.publish(status_);
    action_->on_step(step);  // the goal's feedback and end
  }

  void publish_diagnostics(const lt::node::ControlStep& step) {
    lt::ros_layer::to_msg(step.inputs, inputs_);
    lt::ros_layer::to_msg(step.control, core_.controller().name(), control_);
    diag_.header.stamp = lt::ros_layer::to_ros_time(step.status.stamp);
    diag_.status[0] = inputs_;
    diag_.status[1] = control_;
    diag_pub_.publish(diag_);
    if (step.transition == lt::node::InputsTransition::to_error)
      ROS_ERROR("lpv_tracker_controller: %s", step.inputs.message);
    if (step.transition == lt::node::InputsTransition::recovered)
      ROS_INFO("lpv_tracker_controller: inputs good again, tracking");
    if (step.control.level != control_level_) {  // the gate, the end of the reference
      if (step.control.level == lt::node::DiagnosticLevel::error)
        ROS_ERROR("lpv_tracker_controller: %s", step.control.message);
      else if (step.status.reference_finished)
        ROS_INFO("lpv_tracker_controller: %s", step.control.message);
      control_level_ = step.control.level;
    }
  }

  Params p_;
  lt::node::ControllerCore core_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener tf_listener_;
  lt::ros_layer::ImuMountings mountings_;
  std::string tf_error_;  ///< why the latest IMU mounting lookup failed

  ros::Publisher cmd_pub_, status_pub_, path_pub_, diag_pub_;
  ros::Subscriber odom_sub_, imu_sub_, truth_sub_, path_sub_;
  ros::Timer timer_;
  std::unique_ptr<lt::ros_layer::FollowPathServer> action_;
  boost::recursive_mutex tuning_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<TuningConfig>> tuning_;

  // preallocated outgoing messages
  geometry_msgs::Twist cmd_;
  lpv_tracker::TrackingStatus status_;
  diagnostic_msgs::DiagnosticArray diag_;
  diagnostic_updater::DiagnosticStatusWrapper inputs_, control_;
  lt::node::DiagnosticLevel control_level_ = lt::node::DiagnosticLevel::ok;  ///< last published
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "lpv_tracker_controller");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    ControllerNode node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("lpv_tracker_controller: %s", e.what());
    std::fprintf(stderr, "lpv_tracker_controller: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
