// lpv_tracker_controller: the trajectory-tracking controller as a ROS 1 node. A thin layer over
// the core (docs/design.md section 1): messages are converted at the edge, the reference, the three
// pitch estimators (eqs. 21-25) and the controller (eq. 8 with eq. 11) are the core's.
//
//   subscribes  odom (nav_msgs/Odometry), imu/data_raw (sensor_msgs/Imu)        TCP_NODELAY
//               ~reference_topic (nav_msgs/Path with a stamp per pose), when set
//   publishes   cmd_vel (geometry_msgs/Twist), tracking_status (lpv_tracker/TrackingStatus),
//               reference_path (nav_msgs/Path, latched), diagnostics (diagnostic_msgs)
//
// Stale (older than the timeouts) or non-finite input gives a zero cmd_vel and an ERROR
// diagnostic; control resumes when good input returns. All parameters: Params::read().
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Twist.h>
#include <lpv_tracker/PlantTruth.h>
#include <lpv_tracker/TrackingStatus.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "lpv_tracker/imu_sample_timing.hpp"
#include "lpv_tracker/io/gain_file.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/kalman_pitch_filter.hpp"
#include "lpv_tracker/pitch_estimator.hpp"
#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/tracking_controller.hpp"
#include "lpv_tracker/tracking_error.hpp"
#include "path_reference.hpp"
#include "ros_params.hpp"

namespace lt = lpv_tracker;
using lt::ros_layer::ParamError;
using lt::ros_layer::require;
using lt::ros_layer::require_positive;

namespace {

constexpr double kPi = 3.14159265358979323846;
/// The inputs diagnostic stays WARN this long after an out-of-order odometry / IMU message [s].
constexpr double kOutOfOrderWarnHold = 1.0;

/// Every parameter of the node, with its default (README "ROS 1" table).
struct Params {
  std::string controller = "lpv";  ///< lpv | nonlinear | linear
  std::string gains;  ///< gain file; empty: config/gains/paper.yaml (linear: linear.yaml)
  std::string polytope_gains = std::string(LPV_TRACKER_CONFIG_DIR) + "/gains/paper.yaml";
  bool allow_unverified_gains = false;
  double nonlinear_g = 40.0;              ///< [1/m^2]
  double nonlinear_zeta = 0.6;            ///< [-]
  std::string tilt_mode = "feedforward";  ///< feedforward | whole | off
  double max_tilt_deg = 60.0;             ///< clamp of |theta_hat| in eq. (11) [deg]
  std::string estimator = "kf";           ///< kf | accel | gyro
  double kalman_q = 0.01;                 ///< eq. (25)
  double kalman_r = 0.0;  ///< eq. (25) [rad^2]; 0 = (accel_noise_std / g)^2 of the scenario
  double kalman_initial_bias = 0.0;            ///< [rad/s], paper sign
  std::string initial_pitch_source = "accel";  ///< odom | accel | value
  double initial_pitch = 0.0;                  ///< [rad] for initial_pitch_source = value
  std::string scenario;                        ///< scenario file holding the reference
  std::string reference_topic;          ///< nav_msgs/Path topic of a timed reference (replaces it)
  double odom_timeout = 0.1;            ///< [s]
  double imu_timeout = 0.1;             ///< [s]
  double imu_gap_timeout = 0.05;        ///< [s] IMU dropout: coast as sim::ClosedLoopOptions does
  double imu_gap_pitch_rate_std = 0.5;  ///< [rad/s] unmeasured pitch rate while coasting
  double control_rate = 100.0;    ///< [Hz]: timer rate (trigger timer) or watchdog rate (odom)
  std::string trigger = "timer";  ///< timer | odom
  /// trigger odom, simulation: wait until the newest IMU sample that plant_truth of the
  /// odometry's stamp reports (imu_stamp) is in (deterministic lockstep).
  bool sync_imu = false;
  double diagnostic_period = 1.0;  ///< [s]
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string imu_frame = "imu_link";
  double path_resolution = 0.05;  ///< reference_path sample spacing [s]
  /// Outgoing queue of the publishers [messages]: small on a robot (a late cmd_vel is a wrong
  /// one); sim.launch makes it deep so that rosbag keeps up with lockstep.
  int queue_size = 10;

  static Params read(const ros::NodeHandle& pnh) {
    lt::ros_layer::ParamReader r(pnh);
    Params p;
    r.get_choice("controller", p.controller, {"lpv", "nonlinear", "linear"});
    r.get("gains", p.gains);
    if (p.gains.empty())  // the lpv_sim defaults
      p.gains = std::string(LPV_TRACKER_CONFIG_DIR) + "/gains/" +
                (p.controller == "linear" ? "linear.yaml" : "paper.yaml");
    r.get("polytope_gains", p.polytope_gains);
    r.get("allow_unverified_gains", p.allow_unverified_gains);
    r.get("nonlinear_g", p.nonlinear_g);
    r.get("nonlinear_zeta", p.nonlinear_zeta);
    r.get_choice("tilt_mode", p.tilt_mode, {"feedforward", "whole", "off"});
    r.get("max_tilt_deg", p.max_tilt_deg);
    r.get_choice("estimator", p.estimator, {"kf", "accel", "gyro"});
    r.get("kalman_q", p.kalman_q);
    r.get("kalman_r", p.kalman_r);
    r.get("kalman_initial_bias", p.kalman_initial_bias);
    r.get_choice("initial_pitch_source", p.initial_pitch_source, {"odom", "accel", "value"});
    r.get("initial_pitch", p.initial_pitch);
    r.get("scenario", p.scenario);
    r.get("reference_topic", p.reference_topic);
    r.get("odom_timeout", p.odom_timeout);
    r.get("imu_timeout", p.imu_timeout);
    r.get("imu_gap_timeout", p.imu_gap_timeout);
    r.get("imu_gap_pitch_rate_std", p.imu_gap_pitch_rate_std);
    r.get("control_rate", p.control_rate);
    r.get_choice("trigger", p.trigger, {"timer", "odom"});
    r.get("sync_imu", p.sync_imu);
    r.get("diagnostic_period", p.diagnostic_period);
    r.get("odom_frame", p.odom_frame);
    r.get("base_frame", p.base_frame);
    r.get("imu_frame", p.imu_frame);
    r.get("path_resolution", p.path_resolution);
    r.get("queue_size", p.queue_size);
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
    require(!scenario.empty() || !reference_topic.empty(), "scenario",
            "is required (the scenario file of the reference) unless ~reference_topic is set");
    require_positive(odom_timeout, "odom_timeout", "[s]");
    require_positive(imu_timeout, "imu_timeout", "[s]");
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
    require_positive(path_resolution, "path_resolution", "[s]");
    require(queue_size >= 1, "queue_size", "must be >= 1");
  }
};

/// Loads a gain file, naming the parameter in the error.
lt::io::GainFile load_gains(const std::string& param, const std::string& path, bool unverified) {
  lt::io::GainLoadOptions o;
  o.allow_unverified = unverified;
  try {
    return lt::io::load_gain_file(path, o);
  } catch (const std::exception& e) {
    throw ParamError(param, e.what());
  }
}

bool finite3(double a, double b, double c) {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

class ControllerNode {
 public:
  ControllerNode(ros::NodeHandle& nh, const ros::NodeHandle& pnh) : p_(Params::read(pnh)) {
    build_core();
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
    init_messages();
    if (reference_) publish_path();
    const std::string source = reference_ ? p_.scenario : "topic " + path_sub_.getTopic();
    ROS_INFO(
        "lpv_tracker_controller: %s controller, estimator %s, tilt %s, trigger %s%s, "
        "reference %s",
        p_.controller.c_str(), p_.estimator.c_str(), p_.tilt_mode.c_str(), p_.trigger.c_str(),
        p_.sync_imu ? " (IMU-synchronised)" : "", source.c_str());
  }

 private:
  // --- set-up -------------------------------------------------------------------------------
  void build_core() {
    lt::io::Scenario scenario;
    if (!p_.scenario.empty()) {
      try {
        scenario = lt::io::load_scenario_file(p_.scenario);
      } catch (const std::exception& e) {
        throw ParamError("scenario", e.what());
      }
      if (p_.reference_topic.empty()) reference_.emplace(scenario.reference);
    }

    lt::TiltCompensationConfig<double> tilt;
    tilt.mode = p_.tilt_mode == "off"     ? lt::TiltCompensationMode::off
                : p_.tilt_mode == "whole" ? lt::TiltCompensationMode::whole_command
                                          : lt::TiltCompensationMode::feedforward_only;
    tilt.max_tilt = p_.max_tilt_deg * kPi / 180.0;
    if (p_.controller == "nonlinear") {
      lt::NonlinearControllerConfig<double> c;
      c.g = p_.nonlinear_g;
      c.zeta = p_.nonlinear_zeta;
      controller_ = std::make_unique<lt::NonlinearController<double>>(c, tilt);
    } else {
      const lt::io::GainFile g = load_gains("gains", p_.gains, p_.allow_unverified_gains);
      if (p_.controller == "linear") {
        if (!g.schedule.K1.isZero(0.0))
          throw ParamError("gains", p_.gains + ": K1: must be zero for controller linear");
        controller_ = std::make_unique<lt::LinearController<double>>(g.schedule.K0, tilt);
      } else {
        controller_ = std::make_unique<lt::LpvController<double>>(g.schedule, tilt);
      }
      if (p_.controller == "lpv") polytope_ = {g.schedule.p_min, g.schedule.p_max};
    }
    if (p_.controller != "lpv") {
      const lt::io::GainFile g =
          load_gains("polytope_gains", p_.polytope_gains, p_.allow_unverified_gains);
      polytope_ = {g.schedule.p_min, g.schedule.p_max};
    }
    // eq. (25): R = Var(eta_a) ~ (sigma_a / g)^2 for white accelerometer noise (as lpv_sim).
    const double sigma_a = scenario.imu.accel_noise_std;
    kalman_r_ = p_.kalman_r > 0.0     ? p_.kalman_r
                : p_.scenario.empty() ? lt::KalmanPitchConfig<double>{}.r
                                      : std::max(sigma_a * sigma_a / (9.81 * 9.81), 1e-8);
    // The IMU period until a regular spacing is seen: the scenario's, or 100 Hz.
    lt::ImuSampleTimingConfig<double> timing;
    timing.gap_timeout = p_.imu_gap_timeout;
    timing.nominal_period = p_.scenario.empty() ? 0.01 : 1.0 / scenario.imu.rate_hz;
    if (!(timing.nominal_period < timing.gap_timeout))
      throw ParamError("imu_gap_timeout", "must be longer than the IMU period (" +
                                              std::to_string(timing.nominal_period) + " s)");
    imu_timing_ = lt::ImuSampleTiming<double>(timing);
    if (p_.initial_pitch_source != "odom") make_estimators(p_.initial_pitch);
  }

  void make_estimators(double pitch0) {
    const bool from_accel = p_.initial_pitch_source == "accel";
    lt::KalmanPitchConfig<double> k;
    k.q = p_.kalman_q;
    k.r = kalman_r_;
    k.initial_bias = p_.kalman_initial_bias;
    k.coast_pitch_rate_std = p_.imu_gap_pitch_rate_std;
    k.init_pitch_from_accel = from_accel;
    k.initial_pitch = from_accel ? 0.0 : pitch0;
    lt::GyroPitchConfig<double> g;
    g.init_pitch_from_accel = from_accel;
    g.initial_pitch = from_accel ? 0.0 : pitch0;
    kalman_.emplace(k);
    accel_.emplace();
    gyro_.emplace(g);
  }

  void init_messages() {
    status_.header.frame_id = p_.odom_frame;
    diag_.status.resize(2);
    auto& in = diag_.status[0];
    in.name = "lpv_tracker_controller: inputs";
    in.hardware_id = ros::this_node::getName();
    in.values.resize(8);
    const char* in_keys[] = {"odom_age [s]",
                             "imu_age [s]",
                             "invalid odom messages",
                             "invalid imu messages",
                             "zero commands",
                             "imu gaps coasted",
                             "out-of-order odom dropped",
                             "out-of-order imu dropped"};
    for (int i = 0; i < 8; ++i) in.values[i].key = in_keys[i];
    auto& ct = diag_.status[1];
    ct.name = "lpv_tracker_controller: control";
    ct.hardware_id = in.hardware_id;
    ct.values.resize(5);
    const char* ct_keys[] = {"controller", "parameter clamped steps", "tilt clamped steps",
                             "outside polytope steps", "control steps"};
    for (int i = 0; i < 5; ++i) ct.values[i].key = ct_keys[i];
    ct.values[0].value = controller_->name();
  }

  void publish_path() {
    nav_msgs::Path path;
    path.header.frame_id = p_.odom_frame;
    path.header.stamp = ros::Time::now();
    for (const auto& s : reference_->sample(p_.path_resolution)) {
      geometry_msgs::PoseStamped ps;
      ps.header.frame_id = p_.odom_frame;
      ps.pose.position.x = s.x;
      ps.pose.position.y = s.y;
      ps.pose.orientation.z = std::sin(s.psi / 2);
      ps.pose.orientation.w = std::cos(s.psi / 2);
      path.poses.push_back(ps);
    }
    path_pub_.publish(path);
  }

  /// A planner's timed path: replaces the reference (the previous one stays if it is bad).
  void on_path(const nav_msgs::Path::ConstPtr& m) {
    std::vector<lt::ros_layer::TimedPose> poses;
    poses.reserve(m->poses.size());
    for (const auto& ps : m->poses) {
      const auto& q = ps.pose.orientation;
      const double yaw =
          std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
      poses.push_back({ps.header.stamp.isZero() ? NAN : rel(ps.header.stamp), ps.pose.position.x,
                       ps.pose.position.y, yaw});
    }
    try {
      path_.emplace(std::move(poses));
    } catch (const std::exception& e) {
      ROS_ERROR("lpv_tracker_controller: %s rejected: %s", path_sub_.getTopic().c_str(), e.what());
      return;
    }
    path_pub_.publish(*m);
    ROS_INFO("lpv_tracker_controller: new reference path, %zu poses over %.2f s", m->poses.size(),
             path_->end_time() - path_->start_time());
  }

  // --- inputs -------------------------------------------------------------------------------
  /// Seconds since the node's time origin (the first stamp it saw), for well-conditioned dt.
  double rel(const ros::Time& t) {
    if (!have_origin_) {
      origin_ = t;
      have_origin_ = true;
    }
    return (t - origin_).toSec();
  }

  void on_odom(const nav_msgs::Odometry::ConstPtr& m) {
    const auto& q = m->pose.pose.orientation;
    const auto& pos = m->pose.pose.position;
    const auto& tw = m->twist.twist;
    const bool ok = finite3(pos.x, pos.y, pos.z) && finite3(q.x, q.y, q.z) && std::isfinite(q.w) &&
                    finite3(tw.linear.x, tw.linear.y, tw.linear.z) &&
                    finite3(tw.angular.x, tw.angular.y, tw.angular.z) &&
                    (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w) > 1e-12;
    const double t = rel(m->header.stamp);
    // Older than the newest message (replayed, re-ordered): dropped, or it would replace the
    // newer pose. Unless the newest is ahead of the clock by more than odom_timeout: the clock
    // went back (rosbag loop, restarted simulation) or it was stamped in the future.
    if (have_odom_ && t < odom_t_ && odom_t_ - rel(ros::Time::now()) <= p_.odom_timeout) {
      ++odom_out_of_order_;
      last_odom_out_of_order_ = ros::Time::now();
      ROS_WARN_THROTTLE(1.0,
                        "lpv_tracker_controller: odometry stamped %.3f s before the newest "
                        "one: dropped (out of order)",
                        odom_t_ - t);
      return;
    }
    odom_t_ = t;
    have_odom_ = true;
    odom_stamp_ = m->header.stamp;
    odom_invalid_ = !ok;
    if (!ok) {
      ++invalid_odom_;
    } else {
      // yaw and pitch as the plant defines them: psi = atan2(x_b.y, x_b.x), theta = asin(x_b.z)
      const Eigen::Matrix3d R =
          Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
      pose_ = {pos.x, pos.y, std::atan2(R(1, 0), R(0, 0))};
      have_good_pose_ = true;
      if (!kalman_) {  // initial_pitch_source = odom: the robot starts at a known pitch
        make_estimators(std::asin(std::max(-1.0, std::min(1.0, R(2, 0)))));
        imu_t_ = odom_t_;  // the pitch is fresh as of this stamp
        have_imu_ = true;
      }
    }
    if (!have_ref_start_ && ok) {
      ref_t0_ = odom_t_;
      have_ref_start_ = true;
    }
    if (p_.trigger == "odom") {
      pending_ = true;
      try_control_on_odom();
    }
  }

  void on_truth(const lpv_tracker::PlantTruth::ConstPtr& m) {
    sync_stamp_ = m->header.stamp;
    sync_imu_stamp_ = m->imu_stamp;
    try_control_on_odom();
  }

  void on_imu(const sensor_msgs::Imu::ConstPtr& m) {
    last_imu_stamp_ = m->header.stamp;
    const auto& a = m->linear_acceleration;
    const auto& w = m->angular_velocity;
    const double t = rel(m->header.stamp);
    if (!finite3(a.x, a.y, a.z) || !finite3(w.x, w.y, w.z) || !std::isfinite(t)) {
      imu_invalid_ = true;
      ++invalid_imu_;
      try_control_on_odom();
      return;
    }
    imu_invalid_ = false;
    // Older than the newest sample (replayed, re-ordered): dropped, as odometry; it would reset
    // the estimators and, as the newest, make the IMU look stale. Unless the newest is ahead of
    // the clock by more than imu_timeout (time went back: rosbag loop, restarted simulation; or
    // stamped in the future): then the estimators reset (dt < 0).
    if (have_imu_newest_ && t < imu_newest_t_ &&
        imu_newest_t_ - rel(ros::Time::now()) <= p_.imu_timeout) {
      ++imu_out_of_order_;
      last_imu_out_of_order_ = ros::Time::now();
      ROS_WARN_THROTTLE(1.0,
                        "lpv_tracker_controller: IMU sample stamped %.3f s before the newest "
                        "one: dropped (out of order)",
                        imu_newest_t_ - t);
      return;
    }
    imu_newest_t_ = t;
    have_imu_newest_ = true;
    if (!kalman_) return;  // waiting for the first odometry (initial_pitch_source = odom)
    sample_.specific_force = {a.x, a.y, a.z};
    sample_.angular_rate = {w.x, w.y, w.z};
    // dt since the previous sample; a spacing over imu_gap_timeout is a dropout that the
    // estimators coast through, as in sim::ClosedLoop (ImuSampleTiming, KalmanPitchFilter::coast).
    const lt::ImuSampleInterval<double> in = imu_timing_.next(t);
    kalman_->coast(in.gap);
    kalman_->update(sample_, in.dt_rate);  // eqs. (23)-(25)
    accel_->update(sample_, in.dt);        // eq. (21)
    gyro_->update(sample_, in.dt_rate);    // eq. (22)
    imu_t_ = t;
    have_imu_ = true;
    try_control_on_odom();
  }

  void on_timer(const ros::TimerEvent&) {
    const ros::Time now = ros::Time::now();
    if (p_.trigger == "timer") {
      control(have_origin_ ? rel(now) : 0.0, now);
    } else if (!p_.sync_imu && have_odom_ && std::abs(rel(now) - odom_t_) > p_.odom_timeout) {
      control(rel(now), now);  // watchdog: odometry stopped (or stamped ahead of the clock)
    }
    // No watchdog in lockstep (sync_imu): the plant drives /clock and stops it when it stops,
    // and /clock (roscpp subscribes to it without TCP_NODELAY) may reach this node well after
    // the odometry published after it. A watchdog would fire on a late clock, not on late
    // odometry, and answer the plant's state with a spurious zero command.
  }

  /// trigger odom: one control step per odometry message; with sync_imu once plant_truth of
  /// the same stamp came and the IMU sample it names is in (deterministic lockstep).
  void try_control_on_odom() {
    if (p_.trigger != "odom" || !pending_) return;
    if (p_.sync_imu && (sync_stamp_ != odom_stamp_ || last_imu_stamp_ < sync_imu_stamp_)) return;
    pending_ = false;
    control(odom_t_, odom_stamp_);
  }

  // --- control step (no allocation beyond the messages' own) -------------------------------
  void control(double t_now, const ros::Time& stamp) {
    const double odom_age = have_odom_ ? t_now - odom_t_ : INFINITY;
    const double imu_age = have_imu_ ? t_now - imu_t_ : INFINITY;
    // Fresh = stamped within the timeout of t_now, either side: a stamp ahead (clock jumped
    // back, or a sender's clock ahead) would otherwise count as fresh until t_now catches up.
    const bool odom_stale = !have_odom_ || std::abs(odom_age) > p_.odom_timeout;
    const bool imu_stale = !have_imu_ || std::abs(imu_age) > p_.imu_timeout;
    const bool invalid = odom_invalid_ || imu_invalid_;
    ++steps_;

    lpv_tracker::TrackingStatus& s = status_;
    s.header.stamp = stamp;
    s.odom_stale = odom_stale;
    s.imu_stale = imu_stale;
    s.input_invalid = invalid;
    lt::ControlResult<double> u;
    u.status = lt::kInvalidInput;
    lt::ReferenceSample<double> ref;
    double tr = 0.0;
    if (reference_) {  // the scenario's: time 0 = the first good odometry
      tr = have_ref_start_ ? odom_t_ - ref_t0_ : 0.0;
      ref = reference_->evaluate(tr);
    } else if (path_) {  // a planner's: absolute stamps
      tr = odom_t_ - path_->start_time();
      ref = path_->evaluate(odom_t_);
    }
    const bool no_reference = !reference_ && !path_;
    const lt::PitchEstimate<double>* est = selected_estimate();
    if (!odom_stale && !imu_stale && !invalid && !no_reference && est)
      u = controller_->compute(pose_, ref, est->pitch);
    const bool zero = !u.valid();
    cmd_.linear.x = zero ? 0.0 : u.command.v;
    cmd_.angular.z = zero ? 0.0 : u.command.omega;
    cmd_pub_.publish(cmd_);

    // eq. (6) also while the command is zero (stale IMU, no reference yet...), from the last
    // good pose: the status keeps telling how far the robot is from the reference.
    const lt::Vector3<double> e =
        zero && have_good_pose_ ? lt::tracking_error(pose_, ref) : u.error;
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
    s.v_cmd = cmd_.linear.x;
    s.omega_cmd = cmd_.angular.z;
    s.pitch = est ? est->pitch : NAN;
    s.bias = kalman_ ? kalman_->estimate().bias : NAN;
    s.pitch_kf = kalman_ ? kalman_->estimate().pitch : NAN;
    s.pitch_accel = accel_ ? accel_->estimate().pitch : NAN;
    s.pitch_gyro = gyro_ ? gyro_->estimate().pitch : NAN;
    s.status = u.status;
    s.param_clamped = u.has(lt::kParameterClamped);
    s.tilt_clamped = u.has(lt::kTiltClamped);
    s.outside_polytope =
        !zero && !ref.finished && (u.v_r < polytope_[0] - 1e-9 || u.v_r > polytope_[1] + 1e-9);
    s.reference_finished = ref.finished;
    s.no_reference = no_reference;

    zero_commands_ += zero ? 1 : 0;
    param_clamped_ += s.param_clamped ? 1 : 0;
    tilt_clamped_ += s.tilt_clamped ? 1 : 0;
    outside_ += s.outside_polytope ? 1 : 0;
    update_diagnostics(stamp, odom_stale, imu_stale, invalid, odom_age, imu_age, zero, u);
    // Last, so that a recorder that has this status knows how many diagnostics came before it.
    s.step = steps_;
    s.diagnostics_published = diagnostics_published_;
    status_pub_.publish(s);
  }

  /// Out-of-order messages were dropped within the last kOutOfOrderWarnHold (clock time).
  static bool recent(std::uint64_t count, const ros::Time& last) {
    return count > 0 && std::abs((ros::Time::now() - last).toSec()) < kOutOfOrderWarnHold;
  }

  const lt::PitchEstimate<double>* selected_estimate() const noexcept {
    if (!kalman_) return nullptr;
    if (p_.estimator == "accel") return &accel_->estimate();
    if (p_.estimator == "gyro") return &gyro_->estimate();
    return &kalman_->estimate();
  }

  void update_diagnostics(const ros::Time& stamp, bool odom_stale, bool imu_stale, bool invalid,
                          double odom_age, double imu_age, bool zero,
                          const lt::ControlResult<double>& u) {
    using diagnostic_msgs::DiagnosticStatus;
    std::uint8_t in_level = DiagnosticStatus::OK;
    const char* in_msg = "inputs fresh and finite";
    if (odom_invalid_) {
      in_level = DiagnosticStatus::ERROR, in_msg = "non-finite odometry: cmd_vel zero";
    } else if (imu_invalid_) {
      in_level = DiagnosticStatus::ERROR, in_msg = "non-finite IMU sample: cmd_vel zero";
    } else if (odom_stale) {
      in_level = DiagnosticStatus::ERROR,
      in_msg = !have_odom_ ? "no odometry received yet: cmd_vel zero"
               : odom_age < 0.0
                   ? "odometry stamped ahead of the clock by more than odom_timeout (time went "
                     "backwards?): cmd_vel zero"
                   : "odometry stale (older than odom_timeout): cmd_vel zero";
    } else if (imu_stale) {
      in_level = DiagnosticStatus::ERROR,
      in_msg = !have_imu_ ? "no IMU sample received yet: cmd_vel zero"
               : imu_age < 0.0
                   ? "IMU stamped ahead of the clock by more than imu_timeout (time went "
                     "backwards?): cmd_vel zero"
                   : "IMU stale (older than imu_timeout): cmd_vel zero";
    } else if (!reference_ && !path_) {
      in_level = DiagnosticStatus::ERROR, in_msg = "no reference path received yet: cmd_vel zero";
    } else if (zero) {
      in_level = DiagnosticStatus::ERROR, in_msg = "controller rejected its input: cmd_vel zero";
    } else if (recent(odom_out_of_order_, last_odom_out_of_order_)) {
      in_level = DiagnosticStatus::WARN,
      in_msg = "odometry out of order (older than the newest message): dropped";
    } else if (recent(imu_out_of_order_, last_imu_out_of_order_)) {
      in_level = DiagnosticStatus::WARN,
      in_msg = "IMU out of order (older than the newest sample): dropped";
    }
    (void)invalid;
    std::uint8_t ct_level = DiagnosticStatus::OK;
    const char* ct_msg = "tracking";
    if (u.has(lt::kTiltClamped)) {
      ct_level = DiagnosticStatus::WARN, ct_msg = "pitch estimate clamped at max_tilt_deg";
    } else if (u.has(lt::kParameterClamped)) {
      ct_level = DiagnosticStatus::WARN, ct_msg = "scheduling parameter clamped to [p_min, p_max]";
    } else if (status_.outside_polytope) {
      ct_level = DiagnosticStatus::WARN, ct_msg = "compensated speed v_r outside the polytope";
    }
    const bool changed = in_level != diag_.status[0].level || ct_level != diag_.status[1].level ||
                         in_msg != last_in_msg_ || ct_msg != last_ct_msg_;
    const bool due = !have_diag_ || (stamp - last_diag_).toSec() >= p_.diagnostic_period ||
                     (stamp - last_diag_).toSec() < 0.0;
    if (!changed && !due) return;
    last_in_msg_ = in_msg;
    last_ct_msg_ = ct_msg;
    auto& in = diag_.status[0];
    in.level = in_level;
    in.message = in_msg;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", odom_age);
    in.values[0].value = buf;
    std::snprintf(buf, sizeof buf, "%.4f", imu_age);
    in.values[1].value = buf;
    in.values[2].value = std::to_string(invalid_odom_);
    in.values[3].value = std::to_string(invalid_imu_);
    in.values[4].value = std::to_string(zero_commands_);
    in.values[5].value = std::to_string(imu_timing_.gaps());
    in.values[6].value = std::to_string(odom_out_of_order_);
    in.values[7].value = std::to_string(imu_out_of_order_);
    auto& ct = diag_.status[1];
    ct.level = ct_level;
    ct.message = ct_msg;
    ct.values[1].value = std::to_string(param_clamped_);
    ct.values[2].value = std::to_string(tilt_clamped_);
    ct.values[3].value = std::to_string(outside_);
    ct.values[4].value = std::to_string(steps_);
    diag_.header.stamp = stamp;
    diag_pub_.publish(diag_);
    ++diagnostics_published_;
    last_diag_ = stamp;
    have_diag_ = true;
    if (in_level != last_in_level_) {
      if (in_level == DiagnosticStatus::ERROR) ROS_ERROR("lpv_tracker_controller: %s", in_msg);
      if (in_level == DiagnosticStatus::OK && steps_ > 1)
        ROS_INFO("lpv_tracker_controller: inputs good again, tracking");
      last_in_level_ = in_level;
    }
  }

  Params p_;
  std::optional<lt::ReferenceTrajectory<double>> reference_;  ///< from ~scenario
  std::optional<lt::ros_layer::PathReference> path_;          ///< from ~reference_topic
  std::unique_ptr<lt::TrackingController<double>> controller_;
  std::optional<lt::KalmanPitchFilter<double>> kalman_;
  std::optional<lt::AccelerometerPitch<double>> accel_;
  std::optional<lt::GyroPitch<double>> gyro_;
  std::array<double, 2> polytope_ = {0.2, 0.5};  ///< [p_min, p_max] [m/s]
  double kalman_r_ = 4e-4;

  ros::Publisher cmd_pub_, status_pub_, path_pub_, diag_pub_;
  ros::Subscriber odom_sub_, imu_sub_, truth_sub_, path_sub_;
  ros::Timer timer_;

  // latest inputs
  lt::Pose2<double> pose_{};
  lt::ImuSample<double> sample_{};
  ros::Time origin_, odom_stamp_, last_diag_;
  bool have_origin_ = false, have_odom_ = false, have_imu_ = false, have_ref_start_ = false;
  bool odom_invalid_ = false, imu_invalid_ = false, pending_ = false, have_diag_ = false;
  bool have_good_pose_ = false;            ///< pose_ holds a finite odometry pose
  ros::Time sync_stamp_, sync_imu_stamp_;  ///< latest plant_truth stamp and its imu_stamp
  ros::Time last_imu_stamp_;               ///< of the newest IMU message received
  double odom_t_ = 0, imu_t_ = 0, ref_t0_ = 0;
  lt::ImuSampleTiming<double> imu_timing_;

  // preallocated outgoing messages and counters
  geometry_msgs::Twist cmd_;
  lpv_tracker::TrackingStatus status_;
  diagnostic_msgs::DiagnosticArray diag_;
  std::string last_in_msg_, last_ct_msg_;
  std::uint8_t last_in_level_ = 0;
  std::uint64_t steps_ = 0, invalid_odom_ = 0, invalid_imu_ = 0, zero_commands_ = 0;
  std::uint64_t param_clamped_ = 0, tilt_clamped_ = 0, outside_ = 0;
  std::uint64_t diagnostics_published_ = 0;  ///< diagnostics messages published so far
  std::uint64_t odom_out_of_order_ = 0;  ///< odometry older than the newest: dropped
  std::uint64_t imu_out_of_order_ = 0;   ///< IMU samples older than the newest: dropped
  ros::Time last_odom_out_of_order_, last_imu_out_of_order_;  ///< clock time of the last ones
  double imu_newest_t_ = 0;       ///< stamp of the newest IMU sample accepted (rel()) [s]
  bool have_imu_newest_ = false;  ///< (finite samples; before the estimators exist too)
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
