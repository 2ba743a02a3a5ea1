// lpv_tracker_plant: the ODE plant and IMU model of a scenario file as a ROS 1 node, built by
// the wiring layer's sim::PlantRig (lpv_tracker/sim/plant_rig.hpp), as sim::ClosedLoop builds them.
//
//   subscribes  cmd_vel (geometry_msgs/Twist)                                    TCP_NODELAY
//   publishes   odom (nav_msgs/Odometry, twist in base_link: the truth or simulated wheel
//               odometry, ~odom_source, simulated_odometry.hpp), ground_truth/odom (always the
//               true 3D pose), imu/data_raw (sensor_msgs/Imu: specific force, rate; no
//               orientation), joint_states (the wheels: angle, speed, torque), tf odom ->
//               base_link (~publish_tf) and base_link -> the wheels (~publish_wheel_tf), static
//               base_link -> imu_link, plant_truth (lpv_tracker/PlantTruth), diagnostics
//               (plant_diagnostics.hpp), /clock when /use_sim_time is set, and the scenario's
//               heightfield (if any) as a latched terrain_heightfield marker
//               (visualization_msgs/MarkerArray, heightfield_marker.hpp).
// Parameter names follow diff_drive_controller's (cmd_vel_timeout, odom_frame_id,
// base_frame_id, pose/twist_covariance_diagonal, enable_odom_tf = publish_tf, left/right_wheel);
// the former names are still read with a deprecation WARN (ros_params.hpp).
//
// Modes:
//   realtime  one control period per control_dt of wall time (/ rate_factor); the latest
//             cmd_vel applies, zero wheel speeds when none came within cmd_vel_timeout.
//   lockstep  publish the sensors of instant t_k, wait for the controller's cmd_vel, apply it,
//             advance one control period: deterministic and as fast as both nodes allow.
// Per cycle the IMU samples of the period are published first and plant_truth last; its
// imu_stamp lets the controller's sync_imu know when all of them are in (messages of
// different topics may arrive in any order; those of one topic arrive in order). At the end the
// node prints (and writes to stats_file) the steps, real-time factor and the imu -> cmd_vel
// latency.
//
// Recording (~bag): the node writes the run's bag itself (run_recorder.hpp): its own topics as
// it publishes them, and the controller's cmd_vel, tracking_status, diagnostics and
// reference_path as it receives them. In lockstep a step is answered only when both cmd_vel and
// the tracking_status of that instant are in, and the diagnostics the status counts are waited
// for at the end, so the bag is complete whatever the speed or the load; a lost message (a gap
// in tracking_status.step, a missing diagnostics message) fails the run (exit 6) and no bag is
// left. In realtime the plant's topics are complete and gaps in tracking_status are errors too.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <lpv_tracker/PlantTruth.h>
#include <lpv_tracker/TrackingStatus.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <nlohmann/json.hpp>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "atomic_file.hpp"
#include "heightfield_marker.hpp"
#include "lpv_tracker/diff_drive.hpp"
#include "lpv_tracker/io/scenario_file.hpp"
#include "lpv_tracker/sim/imu_model.hpp"
#include "lpv_tracker/sim/plant.hpp"
#include "lpv_tracker/sim/plant_rig.hpp"
#include "plant_diagnostics.hpp"
#include "ros_params.hpp"
#include "run_recorder.hpp"
#include "simulated_odometry.hpp"

namespace lt = lpv_tracker;
using lt::ros_layer::ParamError;
using lt::ros_layer::require;
using lt::ros_layer::require_positive;
using Clock = std::chrono::steady_clock;

namespace {

struct Params {
  std::string scenario;            ///< scenario file (required)
  std::string mode = "realtime";   ///< realtime | lockstep
  int seed = -1;                   ///< >= 0 overrides the scenario's seed
  double duration = 0.0;           ///< > 0 overrides the scenario's duration [s]
  double start_time = 1.0;         ///< ROS time of plant time 0 under /use_sim_time [s]
  double rate_factor = 1.0;        ///< realtime: simulated seconds per wall second
  double cmd_vel_timeout = 0.5;    ///< realtime: zero wheel speeds without cmd_vel for this [s]
  double lockstep_timeout = 10.0;  ///< lockstep: give up after this wall time without cmd_vel [s]
  double start_delay = 0.0;        ///< wall time to wait once the controller is connected [s]
  double end_delay = 1.0;          ///< wall time to keep running after the last step [s]
  double connect_timeout = 30.0;   ///< lockstep: wall time to wait for the controller [s]
  /// odom covariance diagonals: x, y, z, roll, pitch, yaw [m^2, rad^2]; the twist's [(m/s)^2,
  /// (rad/s)^2] (the former scalars pose_variance / twist_variance set all six)
  std::vector<double> pose_covariance_diagonal = std::vector<double>(6, 1e-6);
  std::vector<double> twist_covariance_diagonal = std::vector<double>(6, 1e-6);
  std::string odom_frame_id = "odom";
  std::string base_frame_id = "base_link";
  std::string imu_frame = "imu_link";
  std::string left_wheel = "left_wheel_joint";  ///< joint names in joint_states (URDF's)
  std::string right_wheel = "right_wheel_joint";
  std::string left_wheel_frame = "left_wheel";  ///< wheel frames of the wheel tf (URDF links)
  std::string right_wheel_frame = "right_wheel";
  std::string odom_source = "truth";  ///< truth | wheels | wheels_tilt (simulated_odometry.hpp)
  bool publish_tf = true;             ///< odom -> base_link (diff_drive's enable_odom_tf)
  bool publish_wheel_tf = true;       ///< base_link -> the wheel frames
  /// the wheel odometry's radius and track: the robot file's times these (diff_drive's names)
  double wheel_radius_multiplier = 1.0;
  double wheel_separation_multiplier = 1.0;
  double diagnostic_period = 1.0;     ///< [s] of simulated time between diagnostics
  std::string stats_file;  ///< JSON run statistics written here at the end (optional)
  std::string bag;         ///< record the run into this bag (empty: no recording)
  int queue_size = 10000;  ///< outgoing queue of every publisher [messages]
  /// lockstep: at most this many simulated seconds per wall second (0: as fast as possible),
  /// e.g. to watch a run in rviz. Recording needs no limit.
  double max_rate_factor = 0.0;
  bool use_sim_time = false;  ///< the global /use_sim_time: publish /clock

  static Params read(const ros::NodeHandle& pnh) {
    lt::ros_layer::ParamReader r(pnh);
    Params p;
    r.get("scenario", p.scenario);
    r.get_choice("mode", p.mode, {"realtime", "lockstep"});
    r.get("seed", p.seed);
    r.get("duration", p.duration);
    r.get("start_time", p.start_time);
    r.get("rate_factor", p.rate_factor);
    r.get_renamed("cmd_vel_timeout", "cmd_timeout", p.cmd_vel_timeout);
    r.get("lockstep_timeout", p.lockstep_timeout);
    r.get("start_delay", p.start_delay);
    r.get("end_delay", p.end_delay);
    r.get("connect_timeout", p.connect_timeout);
    read_covariance(r, "pose_covariance_diagonal", "pose_variance", p.pose_covariance_diagonal);
    read_covariance(r, "twist_covariance_diagonal", "twist_variance",
                    p.twist_covariance_diagonal);
    r.get_renamed("odom_frame_id", "odom_frame", p.odom_frame_id);
    r.get_renamed("base_frame_id", "base_frame", p.base_frame_id);
    r.get("imu_frame", p.imu_frame);
    r.get_renamed("left_wheel", "left_joint", p.left_wheel);
    r.get_renamed("right_wheel", "right_joint", p.right_wheel);
    r.get("left_wheel_frame", p.left_wheel_frame);
    r.get("right_wheel_frame", p.right_wheel_frame);
    r.get_choice("odom_source", p.odom_source, {"truth", "wheels", "wheels_tilt"});
    // diff_drive_controller calls it enable_odom_tf: a synonym, no WARN
    r.get_renamed("publish_tf", "enable_odom_tf", p.publish_tf, /*deprecated=*/false);
    r.get("publish_wheel_tf", p.publish_wheel_tf);
    r.get("wheel_radius_multiplier", p.wheel_radius_multiplier);
    r.get("wheel_separation_multiplier", p.wheel_separation_multiplier);
    r.get("diagnostic_period", p.diagnostic_period);
    r.get("stats_file", p.stats_file);
    r.get("bag", p.bag);
    r.get("queue_size", p.queue_size);
    r.get("max_rate_factor", p.max_rate_factor);
    r.reject_unknown();
    ros::param::param("/use_sim_time", p.use_sim_time, false);
    p.validate();
    return p;
  }

  void validate() const {
    require(!scenario.empty(), "scenario", "is required");
    require(seed >= -1, "seed", "must be >= 0 (or -1: the scenario's)");
    require(std::isfinite(duration) && duration >= 0.0, "duration",
            "must be finite and >= 0 [s] (0: the scenario's)");
    require(std::isfinite(start_time) && start_time > 0.0, "start_time", "must be > 0 [s]");
    require_positive(rate_factor, "rate_factor", "");
    require_positive(cmd_vel_timeout, "cmd_vel_timeout", "[s]");
    require_positive(lockstep_timeout, "lockstep_timeout", "[s]");
    require(std::isfinite(start_delay) && start_delay >= 0.0, "start_delay", "must be >= 0 [s]");
    require(std::isfinite(end_delay) && end_delay >= 0.0, "end_delay", "must be >= 0 [s]");
    require_positive(connect_timeout, "connect_timeout", "[s]");
    require(queue_size >= 1, "queue_size", "must be >= 1");
    require(std::isfinite(max_rate_factor) && max_rate_factor >= 0.0, "max_rate_factor",
            "must be finite and >= 0 (0: no limit)");
    require_positive(diagnostic_period, "diagnostic_period", "[s]");
    require_positive(wheel_radius_multiplier, "wheel_radius_multiplier", "");
    require_positive(wheel_separation_multiplier, "wheel_separation_multiplier", "");
    for (const auto* c : {&pose_covariance_diagonal, &twist_covariance_diagonal})
      for (double v : *c)
        require(std::isfinite(v) && v >= 0.0,
                c == &pose_covariance_diagonal ? "pose_covariance_diagonal"
                                               : "twist_covariance_diagonal",
                "every value must be finite and >= 0");
    require(!odom_frame_id.empty(), "odom_frame_id", "must not be empty");
    require(!base_frame_id.empty(), "base_frame_id", "must not be empty");
    require(!imu_frame.empty(), "imu_frame", "must not be empty");
    require(!left_wheel.empty(), "left_wheel", "must not be empty");
    require(!right_wheel.empty(), "right_wheel", "must not be empty");
    require(!left_wheel_frame.empty() && left_wheel_frame != right_wheel_frame,
            "left_wheel_frame", "must not be empty nor right_wheel_frame");
    require(!right_wheel_frame.empty(), "right_wheel_frame", "must not be empty");
  }

  /// A covariance diagonal (6 values) or its former scalar name, which sets all six.
  static void read_covariance(lt::ros_layer::ParamReader& r, const std::string& name,
                              const std::string& old, std::vector<double>& diagonal) {
    if (r.uses_former_name(old, name)) {
      double variance = diagonal[0];
      r.get(old, variance);
      diagonal.assign(6, variance);
    } else {
      r.get(name, diagonal, 6);
    }
  }
};

enum class Mode { realtime, lockstep };

/// ~mode, parsed once at load (Params::read has checked it is one of the two).
Mode parse_mode(const std::string& mode) {
  return mode == "lockstep" ? Mode::lockstep : Mode::realtime;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const std::size_t i = std::size_t(pos);
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

class PlantNode {
 public:
  PlantNode(ros::NodeHandle& nh, const ros::NodeHandle& pnh)
      : p_(Params::read(pnh)), scenario_(load(p_)), rig_(scenario_), nh_(nh) {
    const lt::io::Scenario& s = scenario_;
    const double ratio = s.control_dt * s.imu.rate_hz;
    if (mode_ == Mode::lockstep && std::abs(ratio - std::round(ratio)) > 1e-9)
      throw ParamError("mode", "lockstep needs an IMU sample at every control instant: " +
                                   p_.scenario + ": control_dt * imu.rate_hz must be an integer");

    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    ros::SubscribeOptions so = ros::SubscribeOptions::create<geometry_msgs::Twist>(
        "cmd_vel", 10, [this](const geometry_msgs::Twist::ConstPtr& m) { on_cmd(m); },
        ros::VoidPtr(), &cmd_queue_);
    so.transport_hints = hints;
    cmd_sub_ = nh.subscribe(so);
    if (!p_.bag.empty()) {
      recorder_.emplace(p_.bag);
      // The controller's other topics, on the same queue as cmd_vel: received (and written)
      // while this node waits for the answer to a step. At most one of each per step.
      status_sub_ = subscribe<lpv_tracker::TrackingStatus>(
          nh, "tracking_status", [this](const auto& m) { on_status(m); });
      // The controller's diagnostics; this node's own (same topic) are recorded as published.
      diag_sub_ = subscribe<diagnostic_msgs::DiagnosticArray>(
          nh, "diagnostics", [this](const auto& m) {
            if (!m->status.empty() && m->status[0].name.rfind(diag_prefix_, 0) == 0) return;
            record(diag_sub_.getTopic(), *m);
            ++diags_;
          });
      path_sub_ = subscribe<nav_msgs::Path>(nh, "reference_path", [this](const auto& m) {
        record(path_sub_.getTopic(), *m, /*latched=*/true);
      });
    }
    // Deep outgoing queues: in lockstep the controller sets the pace, and another subscriber
    // (rviz, a user's rosbag record) should lag behind rather than lose messages here.
    const int q = p_.queue_size;
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", q);
    truth_odom_pub_ = nh.advertise<nav_msgs::Odometry>("ground_truth/odom", q);
    imu_pub_ = nh.advertise<sensor_msgs::Imu>("imu/data_raw", q);
    joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", q);
    truth_pub_ = nh.advertise<lpv_tracker::PlantTruth>("plant_truth", q);
    tf_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf", q);  // as tf2_ros's broadcaster, deeper
    if (p_.use_sim_time) clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", q);
    if (!s.terrain.heightfield.empty()) {  // drawn once, latched (the strips: terrain_markers.py)
      heightfield_pub_ = nh.advertise<visualization_msgs::MarkerArray>("terrain_heightfield", 1,
                                                                       /*latch=*/true);
      heightfield_pub_.publish(
          lt::ros_layer::heightfield_markers(s.terrain.heightfield, p_.odom_frame_id));
    }
    init_messages();
    latencies_us_.reserve(std::size_t(duration_ / s.control_dt) + 16);
    ROS_INFO(
        "lpv_tracker_plant: %s, %s mode, %.2f s at control_dt %.4f s, seed %llu, odom from %s%s%s"
        "%s%s",
        p_.scenario.c_str(), p_.mode.c_str(), duration_, s.control_dt,
        static_cast<unsigned long long>(s.seed), p_.odom_source.c_str(),
        p_.publish_tf ? "" : ", no odom tf", p_.use_sim_time ? ", publishing /clock" : "",
        recorder_ ? ", recording " : "", recorder_ ? p_.bag.c_str() : "");
  }

  int run() {
    if (!wait_for_peers()) return 4;
    // Advertised once the controller is connected: this node's own publisher would count as
    // a diagnostics publisher in wait_for_peers, which must wait for the controller's.
    diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("diagnostics", p_.queue_size);
    const double dt = scenario_.control_dt;
    wall0_ = Clock::now();
    const auto wall0 = wall0_;
    auto next = wall0;
    if (!publish_state()) return 3;
    while (ros::ok() && !finished()) {
      if (mode_ == Mode::lockstep) {
        if (!wait_for_cmd()) return 5;
        if (p_.max_rate_factor > 0)  // no faster than this, e.g. to watch the run
          std::this_thread::sleep_until(
              wall0 + std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>(plant_->time() / p_.max_rate_factor)));
      } else {
        next += std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(dt / p_.rate_factor));
        cmd_queue_.callAvailable(ros::WallDuration(0));
        // late by more than a period: the node cannot keep this pace (clock diagnostic)
        if (Clock::now() > next + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(dt / p_.rate_factor)))
          ++health_.late_steps;
        std::this_thread::sleep_until(next);
        cmd_queue_.callAvailable(ros::WallDuration(0));
        if (have_cmd_ && std::chrono::duration<double>(Clock::now() - last_cmd_wall_).count() >
                             p_.cmd_vel_timeout) {
          ROS_WARN_THROTTLE(1.0, "lpv_tracker_plant: no cmd_vel for %.2f s: wheels stopped",
                            p_.cmd_vel_timeout);
          ++health_.timeouts;
          health_.cmd_timed_out = true;
          wheels_ = {};
          have_cmd_ = false;
        }
      }
      try {
        plant_->set_wheel_speed_targets(wheels_.left, wheels_.right);
        plant_->step(dt, &*imu_);
      } catch (const lt::sim::PhysicsBlowUp& e) {
        return fail("physics blew up at t = " + std::to_string(plant_->time()) + " s: " +
                    e.what());
      }
      ++steps_;
      // states t_0 .. t_{N-1}: lpv_sim's trace rows
      if (!finished() && !publish_state()) return 3;
    }
    publish_diagnostics(stamp_of(plant_->time()));  // the run's final counts
    const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
    // SIGINT: no bag (the run is not complete), the statistics as far as it got
    if (recorder_ && ros::ok() && !finish_recording()) return 6;
    report(wall);
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(p_.end_delay));
    while (ros::ok() && Clock::now() < end) {
      publish_clock(/*record=*/false);  // keep sim time alive for late subscribers
      cmd_queue_.callAvailable(ros::WallDuration(0.01));
    }
    return 0;
  }

 private:
  /// The physics failed (a blow-up, a non-finite state): ERROR diagnostic and FATAL log;
  /// returns the exit status 3.
  int fail(const std::string& why) {
    ROS_FATAL("lpv_tracker_plant: %s", why.c_str());
    health_.failure = why;
    publish_diagnostics(stamp_of(plant_->time()));
    return 3;
  }

  /// The three statuses of plant_diagnostics.hpp, stamped `stamp`, recorded.
  void publish_diagnostics(const ros::Time& stamp) {
    const double wall = std::chrono::duration<double>(Clock::now() - wall0_).count();
    health_.odometry_rejected = odometry_.rejected();
    health_.report(diag_prefix_.substr(0, diag_prefix_.size() - 1), p_.mode, plant_->time(),
                   wall, mode_ == Mode::lockstep ? 0.0 : p_.rate_factor,
                   plant_->physics_steps(), plant_->state().push_active, diag_);
    diag_.header.stamp = stamp;
    publish(diag_pub_, diag_);
  }

  static lt::io::Scenario load(const Params& p) {
    lt::io::Scenario s;
    try {
      s = lt::io::load_scenario_file(p.scenario);
    } catch (const std::exception& e) {
      throw ParamError("scenario", e.what());
    }
    if (p.seed >= 0) s.seed = std::uint64_t(p.seed);
    if (p.duration > 0) s.duration = p.duration;
    return s;
  }

  bool finished() const { return plant_->time() >= duration_ - 1e-9; }

  template <class M, class F>
  ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, F&& callback) {
    ros::SubscribeOptions so = ros::SubscribeOptions::create<M>(
        topic, p_.queue_size, std::forward<F>(callback), ros::VoidPtr(), &cmd_queue_);
    so.transport_hints = ros::TransportHints().tcpNoDelay();
    return nh.subscribe(so);
  }

  /// Writes msg into the bag (if recording) at the current plant instant.
  template <class M>
  void record(const std::string& topic, const M& msg, bool latched = false) {
    if (recorder_) recorder_->write(topic, stamp_of(plant_->time()), msg, latched);
  }

  template <class M>
  void publish(ros::Publisher& pub, const M& msg) {
    pub.publish(msg);
    record(pub.getTopic(), msg);
  }

  void on_status(const lpv_tracker::TrackingStatus::ConstPtr& m) {
    record(status_sub_.getTopic(), *m);
    status_stamp_ = m->header.stamp;
    // Steps count from 1; in lockstep the first status is step 1 (the controller steps only on
    // this node's odometry, and every connection is up before the first state).
    const std::uint64_t expected =
        have_status_ || mode_ == Mode::lockstep ? status_step_ + 1 : m->step;
    if (m->step > expected) status_lost_ += m->step - expected;
    if (m->step < expected) ++status_out_of_order_;
    status_step_ = m->step;
    status_diags_ = m->diagnostics_published;
    have_status_ = true;
  }

  /// End of a recorded run: waits (up to lockstep_timeout) for the diagnostics the last
  /// tracking_status counts, checks that nothing was lost, then commits the bag.
  bool finish_recording() {
    const auto t0 = Clock::now();
    const bool lockstep = mode_ == Mode::lockstep;
    while (ros::ok() && lockstep && diags_ < status_diags_ &&
           std::chrono::duration<double>(Clock::now() - t0).count() < p_.lockstep_timeout)
      cmd_queue_.callAvailable(ros::WallDuration(0.01));
    cmd_queue_.callAvailable(ros::WallDuration(0));
    std::string lost;
    auto expect = [&lost](const std::string& topic, std::uint64_t got, std::uint64_t want) {
      if (got != want)
        lost += " " + topic + ": " + std::to_string(got) + " of " + std::to_string(want) + ";";
    };
    if (lockstep) {
      expect(cmd_sub_.getTopic(), recorder_->count(cmd_sub_.getTopic()), states_published_);
      expect(status_sub_.getTopic(), recorder_->count(status_sub_.getTopic()), states_published_);
      expect(diag_sub_.getTopic(), diags_, status_diags_);
    }
    if (status_lost_ > 0)
      lost += " " + status_sub_.getTopic() + ": " + std::to_string(status_lost_) +
              " lost (gaps in its step count);";
    if (status_out_of_order_ > 0)
      lost += " " + status_sub_.getTopic() + ": " + std::to_string(status_out_of_order_) +
              " out of order;";
    if (!lost.empty()) {
      ROS_ERROR("lpv_tracker_plant: recording %s is incomplete, not written:%s", p_.bag.c_str(),
                lost.c_str());
      return false;
    }
    try {
      recorder_->commit(stamp_of(plant_->time()), p_.mode, steps_);
    } catch (const std::exception& e) {
      ROS_ERROR("lpv_tracker_plant: ~bag: %s", e.what());
      return false;
    }
    ROS_INFO("lpv_tracker_plant: recorded %s: %zu topics, every message of the run",
             p_.bag.c_str(), recorder_->counts().size());
    return true;
  }

  /// ROS time of plant time t: start_time + t under sim time, else wall time now.
  ros::Time stamp_of(double t) const {
    return p_.use_sim_time ? ros::Time(p_.start_time + t) : ros::Time::now();
  }

  bool wait_for_peers() {
    if (mode_ == Mode::lockstep) {
      const auto t0 = Clock::now();
      // The controller's sync_imu also needs plant_truth (see the header comment).
      // Recording: the controller's tracking_status and diagnostics too, so that the bag has
      // every message from the first state on.
      while (ros::ok() &&
             (odom_pub_.getNumSubscribers() == 0 || imu_pub_.getNumSubscribers() == 0 ||
              truth_pub_.getNumSubscribers() == 0 || cmd_sub_.getNumPublishers() == 0 ||
              (recorder_ && (status_sub_.getNumPublishers() == 0 ||
                             diag_sub_.getNumPublishers() == 0)))) {
        if (std::chrono::duration<double>(Clock::now() - t0).count() > p_.connect_timeout) {
          ROS_FATAL(
              "lpv_tracker_plant: lockstep: no controller connected (odom, imu/data_raw, "
              "plant_truth subscribers -- sync_imu: true -- and a cmd_vel publisher%s) "
              "within connect_timeout %.1f s",
              recorder_ ? "; recording: tracking_status and diagnostics publishers" : "",
              p_.connect_timeout);
          return false;
        }
        publish_clock(/*record=*/false);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(p_.start_delay));
    while (ros::ok() && Clock::now() < end) {
      publish_clock(/*record=*/false);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // Anything sent before the first state is not an answer; the latched reference_path is
    // kept (it is recorded).
    cmd_queue_.callAvailable(ros::WallDuration(0));
    got_cmd_ = have_cmd_ = awaiting_answer_ = false;
    wheels_ = {};
    status_stamp_ = ros::Time();
    return ros::ok();
  }

  /// The answer to the state just published: its cmd_vel and, when recording, its
  /// tracking_status (same stamp), so that both are in the bag before the plant moves on.
  bool answered() const { return got_cmd_ && (!recorder_ || status_stamp_ == state_stamp_); }

  bool wait_for_cmd() {
    const auto t0 = Clock::now();
    while (!answered()) {
      if (!ros::ok()) return false;
      cmd_queue_.callAvailable(ros::WallDuration(0.1));
      if (!answered() &&
          std::chrono::duration<double>(Clock::now() - t0).count() > p_.lockstep_timeout) {
        ROS_FATAL(
            "lpv_tracker_plant: lockstep: no %s within lockstep_timeout %.1f s at t = %.3f s",
            got_cmd_ ? "tracking_status of this instant (recording)" : "cmd_vel",
            p_.lockstep_timeout, plant_->time());
        return false;
      }
    }
    return true;
  }

  void on_cmd(const geometry_msgs::Twist::ConstPtr& m) {
    record(cmd_sub_.getTopic(), *m);
    if (awaiting_answer_) {
      latencies_us_.push_back(
          std::chrono::duration<double, std::micro>(Clock::now() - published_wall_).count());
      awaiting_answer_ = false;
    }
    got_cmd_ = true;
    have_cmd_ = true;
    last_cmd_wall_ = Clock::now();
    ++health_.commands;
    health_.cmd_timed_out = false;
    const double v = m->linear.x, w = m->angular.z;
    // Non-finite, or finite with overflowing wheel speeds (to_wheel_speeds: invalid): zero
    // wheel speeds. ERROR at the first of a run of bad commands, then every 5 s while it lasts.
    const lt::WheelSpeeds<double> ws = lt::to_wheel_speeds(lt::Command<double>{v, w}, diff_drive_);
    health_.cmd_invalid = ws.invalid;
    if (ws.invalid) {
      ++invalid_cmds_;
      ++health_.invalid;
      if (!cmd_invalid_)
        ROS_ERROR(
            "lpv_tracker_plant: non-finite or overflowing cmd_vel (%g m/s, %g rad/s): "
            "wheels stopped",
            v, w);
      else
        ROS_ERROR_THROTTLE(5.0, "lpv_tracker_plant: cmd_vel still invalid (%g m/s, %g rad/s)", v,
                           w);
      cmd_invalid_ = true;
      wheels_ = {};
      return;
    }
    if (cmd_invalid_) ROS_INFO("lpv_tracker_plant: cmd_vel valid again");
    cmd_invalid_ = false;
    if (ws.saturated) {  // both wheels scaled to wheels.max_speed, curvature kept
      ++health_.scaled;
      const lt::Command<double> applied = lt::from_wheel_speeds(ws.left, ws.right, diff_drive_);
      ROS_WARN_THROTTLE(1.0,
                        "lpv_tracker_plant: cmd_vel (%g m/s, %g rad/s) beyond the wheel speed "
                        "limit %g rad/s: scaled to (%g m/s, %g rad/s)",
                        v, w, diff_drive_.max_wheel_speed, applied.v, applied.omega);
    }
    wheels_ = ws;
  }

  void init_messages() {
    odom_.header.frame_id = p_.odom_frame_id;
    odom_.child_frame_id = p_.base_frame_id;
    for (int i = 0; i < 6; ++i) {
      odom_.pose.covariance[i * 7] = p_.pose_covariance_diagonal[i];
      odom_.twist.covariance[i * 7] = p_.twist_covariance_diagonal[i];
    }
    // The truth: exact (zero covariance), in odom_frame_id, which is the simulated world (the
    // wheel odometry starts at the true pose of t = 0).
    truth_odom_.header.frame_id = p_.odom_frame_id;
    truth_odom_.child_frame_id = p_.base_frame_id;
    imu_msg_.header.frame_id = p_.imu_frame;
    imu_msg_.orientation_covariance[0] = -1.0;  // no orientation (REP-145)
    const auto& ip = scenario_.imu;
    for (int i = 0; i < 3; ++i) {
      imu_msg_.angular_velocity_covariance[i * 4] = ip.gyro_noise_std * ip.gyro_noise_std;
      imu_msg_.linear_acceleration_covariance[i * 4] = ip.accel_noise_std * ip.accel_noise_std;
    }
    joints_.name = {p_.left_wheel, p_.right_wheel};
    joints_.position.assign(2, 0.0);
    joints_.velocity.assign(2, 0.0);
    joints_.effort.assign(2, 0.0);
    // One tf message per state: odom -> base_link (publish_tf), then base_link -> the wheels
    // (publish_wheel_tf): the centres at (0, +-track/2, wheel_radius), as ros/urdf's joints.
    if (p_.publish_tf) {
      odom_tf_ = tf_msg_.transforms.size();
      auto& t = tf_msg_.transforms.emplace_back();
      t.header.frame_id = p_.odom_frame_id;
      t.child_frame_id = p_.base_frame_id;
    }
    if (p_.publish_wheel_tf) {
      wheel_tf_ = tf_msg_.transforms.size();
      const auto& robot = scenario_.robot;
      for (int side = 0; side < 2; ++side) {
        auto& t = tf_msg_.transforms.emplace_back();
        t.header.frame_id = p_.base_frame_id;
        t.child_frame_id = side == 0 ? p_.left_wheel_frame : p_.right_wheel_frame;
        t.transform.translation.y = (side == 0 ? 0.5 : -0.5) * robot.track;
        t.transform.translation.z = robot.wheel_radius;
        t.transform.rotation.w = 1.0;
      }
    }
    truth_.header.frame_id = p_.odom_frame_id;
    diag_.status.resize(3);

    geometry_msgs::TransformStamped imu_tf;
    imu_tf.header.stamp = stamp_of(0.0);
    imu_tf.header.frame_id = p_.base_frame_id;
    imu_tf.child_frame_id = p_.imu_frame;
    imu_tf.transform.translation.x = ip.position.x();
    imu_tf.transform.translation.y = ip.position.y();
    imu_tf.transform.translation.z = ip.position.z();
    imu_tf.transform.rotation.w = 1.0;  // IMU axes aligned with base_link
    static_tf_.sendTransform(imu_tf);
    tf2_msgs::TFMessage static_msg;
    static_msg.transforms.push_back(imu_tf);
    record("/tf_static", static_msg, /*latched=*/true);
  }

  /// /clock at the plant's time; recorded once per state, not while waiting.
  void publish_clock(bool record_it) {
    if (!p_.use_sim_time) return;
    clock_.clock = stamp_of(plant_->time());
    clock_pub_.publish(clock_);
    if (record_it) record(clock_pub_.getTopic(), clock_);
  }

  /// Sensors of the current instant: /clock, the period's IMU samples, then odom,
  /// ground_truth/odom, tf, joints, plant_truth (and the diagnostics when due). False (after
  /// fail()) when the state is not finite: nothing of it is published.
  bool publish_state() {
    const lt::sim::PlantState& st = plant_->state();
    if (!finite(st)) return fail("non-finite plant state at t = " + std::to_string(st.time) + " s");
    const ros::Time stamp = stamp_of(st.time);
    state_stamp_ = stamp;
    publish_clock(/*record=*/true);
    while (imu_->has_sample()) {
      const lt::sim::StampedImuSample m = imu_->pop();
      odometry_.on_imu(m);
      imu_msg_.header.stamp = p_.use_sim_time
                                  ? stamp_of(m.time)
                                  : stamp - ros::Duration(std::max(0.0, st.time - m.time));
      const auto& f = m.measured.specific_force;
      const auto& w = m.measured.angular_rate;
      imu_msg_.linear_acceleration.x = f.x();
      imu_msg_.linear_acceleration.y = f.y();
      imu_msg_.linear_acceleration.z = f.z();
      imu_msg_.angular_velocity.x = w.x();
      imu_msg_.angular_velocity.y = w.y();
      imu_msg_.angular_velocity.z = w.z();
      publish(imu_pub_, imu_msg_);
      last_imu_stamp_ = imu_msg_.header.stamp;
      ++imu_published_;
    }
    const lt::ros_layer::OdometryOutput o = odometry_.update(st);
    fill(odom_, stamp, o.position, o.orientation, o.linear, o.angular);
    published_wall_ = Clock::now();
    awaiting_answer_ = true;
    got_cmd_ = false;
    publish(odom_pub_, odom_);
    fill(truth_odom_, stamp, st.position, st.orientation, st.velocity_body,
         st.angular_velocity_body);
    publish(truth_odom_pub_, truth_odom_);

    if (odom_tf_ < tf_msg_.transforms.size()) {  // the published odometry's pose
      auto& t = tf_msg_.transforms[odom_tf_];
      const auto& pp = odom_.pose.pose;
      t.transform.translation.x = pp.position.x;
      t.transform.translation.y = pp.position.y;
      t.transform.translation.z = pp.position.z;
      t.transform.rotation = pp.orientation;
    }
    if (wheel_tf_ < tf_msg_.transforms.size()) {  // rotations about the axle (y), + = forward
      const double angle[2] = {st.left.angle, st.right.angle};
      for (int side = 0; side < 2; ++side) {
        auto& q = tf_msg_.transforms[wheel_tf_ + side].transform.rotation;
        q.y = std::sin(angle[side] / 2);
        q.w = std::cos(angle[side] / 2);
      }
    }
    if (!tf_msg_.transforms.empty()) {
      for (auto& t : tf_msg_.transforms) t.header.stamp = stamp;
      publish(tf_pub_, tf_msg_);
    }

    joints_.header.stamp = stamp;
    joints_.position[0] = st.left.angle;
    joints_.position[1] = st.right.angle;
    joints_.velocity[0] = st.left.speed;
    joints_.velocity[1] = st.right.speed;
    joints_.effort[0] = st.left.torque;
    joints_.effort[1] = st.right.torque;
    publish(joint_pub_, joints_);
    const double max_torque = scenario_.robot.wheel_max_torque * (1.0 - 1e-9);
    if (steps_ > 0 && (std::abs(st.left.torque) >= max_torque ||
                       std::abs(st.right.torque) >= max_torque))
      ++health_.torque_limited_steps;

    truth_.header.stamp = stamp;
    truth_.pitch = st.pitch;
    truth_.roll = st.roll;
    truth_.yaw = st.yaw;
    truth_.ground_speed = st.ground_speed;
    truth_.gyro_bias = -imu_->gyro_bias().y();  // paper sign, as sim::ClosedLoop's bias_true
    truth_.wheel_left_target = st.left.target;
    truth_.wheel_right_target = st.right.target;
    truth_.push_active = st.push_active;
    truth_.physics_steps = plant_->physics_steps();
    truth_.imu_samples = imu_published_;
    truth_.imu_stamp = last_imu_stamp_;
    publish(truth_pub_, truth_);
    ++states_published_;
    if (st.time >= next_diagnostics_ - 1e-9) {  // every diagnostic_period of simulated time
      publish_diagnostics(stamp);
      next_diagnostics_ += p_.diagnostic_period;
    }
    if (recorder_) recorder_->flush();  // written while the controller computes the answer
    return true;
  }

  /// The NaN guard: every value a state message carries is finite.
  static bool finite(const lt::sim::PlantState& st) {
    return st.position.allFinite() && st.orientation.coeffs().allFinite() &&
           st.velocity_body.allFinite() && st.angular_velocity_body.allFinite() &&
           std::isfinite(st.pitch) && std::isfinite(st.roll) && std::isfinite(st.yaw) &&
           std::isfinite(st.ground_speed) && std::isfinite(st.left.angle) &&
           std::isfinite(st.right.angle) && std::isfinite(st.left.speed) &&
           std::isfinite(st.right.speed) && std::isfinite(st.left.torque) &&
           std::isfinite(st.right.torque);
  }

  static void fill(nav_msgs::Odometry& m, const ros::Time& stamp, const Eigen::Vector3d& p,
                   const Eigen::Quaterniond& q, const Eigen::Vector3d& v,
                   const Eigen::Vector3d& w) {
    m.header.stamp = stamp;
    auto& pp = m.pose.pose;
    pp.position.x = p.x();
    pp.position.y = p.y();
    pp.position.z = p.z();
    pp.orientation.x = q.x();
    pp.orientation.y = q.y();
    pp.orientation.z = q.z();
    pp.orientation.w = q.w();
    auto& tw = m.twist.twist;  // in child_frame_id (base_link, FLU)
    tw.linear.x = v.x();
    tw.linear.y = v.y();
    tw.linear.z = v.z();
    tw.angular.x = w.x();
    tw.angular.y = w.y();
    tw.angular.z = w.z();
  }

  void report(double wall) {
    const double sim = plant_->time();
    const double rtf = wall > 0 ? sim / wall : 0.0;
    const double med = percentile(latencies_us_, 0.5), p99 = percentile(latencies_us_, 0.99);
    ROS_INFO(
        "lpv_tracker_plant: done: %llu steps, %.2f s simulated in %.2f s wall (%.1fx real "
        "time), odom->cmd_vel latency median %.0f us, p99 %.0f us",
        static_cast<unsigned long long>(steps_), sim, wall, rtf, med, p99);
    if (p_.stats_file.empty()) return;
    nlohmann::ordered_json j;
    j["mode"] = p_.mode;
    j["steps"] = steps_;
    j["states_published"] = states_published_;
    j["imu_published"] = imu_published_;
    j["sim_time_s"] = sim;
    j["wall_time_s"] = wall;
    j["real_time_factor"] = rtf;
    j["latency_samples"] = latencies_us_.size();
    j["latency_median_us"] = std::isfinite(med) ? med : -1.0;
    j["latency_p99_us"] = std::isfinite(p99) ? p99 : -1.0;
    j["invalid_cmds"] = invalid_cmds_;
    const bool recorded = recorder_ && recorder_->committed();
    j["bag"] = recorded ? nlohmann::ordered_json(p_.bag) : nlohmann::ordered_json(nullptr);
    j["recorded"] = recorded ? nlohmann::ordered_json(recorder_->counts())
                             : nlohmann::ordered_json::object();  // messages per topic in it
    try {
      lt::apps::write_file_atomically(p_.stats_file, j.dump(2) + "\n");
    } catch (const std::exception& e) {
      ROS_ERROR("lpv_tracker_plant: ~stats_file: %s", e.what());
    }
  }

  Params p_;
  const Mode mode_ = parse_mode(p_.mode);
  lt::io::Scenario scenario_;
  /// Plant, IMU model (seeded as sim::ClosedLoop's), disturbances: the wiring layer's.
  lt::sim::PlantRig rig_;
  lt::sim::Plant* const plant_ = &rig_.plant;
  lt::sim::ImuModel* const imu_ = &rig_.imu;
  const lt::DiffDriveConfig<double>& diff_drive_ = rig_.diff_drive;
  const double duration_ = rig_.duration;
  ros::NodeHandle nh_;
  lt::ros_layer::SimulatedOdometry odometry_{lt::ros_layer::parse_odom_source(p_.odom_source),
                                             scenario_,
                                             plant_->state(),
                                             imu_->period(),
                                             p_.wheel_radius_multiplier,
                                             p_.wheel_separation_multiplier};
  lt::ros_layer::PlantHealth health_;
  /// "<node name>:", the prefix of this node's diagnostic status names
  const std::string diag_prefix_ = ros::this_node::getName().substr(1) + ":";
  double next_diagnostics_ = 0.0;  ///< plant time of the next diagnostics [s]
  Clock::time_point wall0_ = Clock::now();  ///< start of the run

  ros::CallbackQueue cmd_queue_;  ///< cmd_vel and, when recording, the controller's topics
  ros::Subscriber cmd_sub_, status_sub_, diag_sub_, path_sub_;
  std::optional<lt::ros_layer::RunRecorder> recorder_;  ///< when ~bag is set
  ros::Time state_stamp_, status_stamp_;  ///< of the last state published / status received
  std::uint64_t status_step_ = 0;         ///< step of the last tracking_status
  std::uint64_t status_diags_ = 0;        ///< its diagnostics_published
  std::uint64_t status_lost_ = 0, status_out_of_order_ = 0, diags_ = 0;
  bool have_status_ = false;
  ros::Publisher odom_pub_, truth_odom_pub_, imu_pub_, joint_pub_, truth_pub_, clock_pub_,
      tf_pub_, diag_pub_, heightfield_pub_;
  tf2_ros::StaticTransformBroadcaster static_tf_;

  lt::WheelSpeeds<double> wheels_{};
  ros::Time last_imu_stamp_;  ///< of the newest imu/data_raw message (zero before the first)
  bool got_cmd_ = false, have_cmd_ = false, awaiting_answer_ = false;
  bool cmd_invalid_ = false;  ///< the last cmd_vel was non-finite or overflowed
  Clock::time_point last_cmd_wall_, published_wall_;
  std::vector<double> latencies_us_;
  std::uint64_t steps_ = 0, states_published_ = 0, imu_published_ = 0, invalid_cmds_ = 0;

  nav_msgs::Odometry odom_, truth_odom_;
  diagnostic_msgs::DiagnosticArray diag_;
  sensor_msgs::Imu imu_msg_;
  sensor_msgs::JointState joints_;
  tf2_msgs::TFMessage tf_msg_{};  ///< odom -> base_link (publish_tf), the wheels (publish_wheel_tf)
  std::size_t odom_tf_ = SIZE_MAX, wheel_tf_ = SIZE_MAX;  ///< their indices (SIZE_MAX: none)
  lpv_tracker::PlantTruth truth_;
  rosgraph_msgs::Clock clock_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "lpv_tracker_plant");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    PlantNode node(nh, pnh);
    ros::AsyncSpinner spinner(1);  // the global queue (publisher connections, tf, parameters)
    spinner.start();
    return node.run();
  } catch (const std::exception& e) {
    ROS_FATAL("lpv_tracker_plant: %s", e.what());
    std::fprintf(stderr, "lpv_tracker_plant: error: %s\n", e.what());
    return 2;
  }
}
