<?xml version="1.0"?>
<!-- The tracking controller alone, for a real robot (wall time, REP-105 frames):
       roslaunch lpv_tracker controller.launch reference:=/path/to/reference.yaml odom:=/wheel/odom
       roslaunch lpv_tracker controller.launch reference_topic:=/move_base/NavfnROS/plan
       roslaunch lpv_tracker controller.launch scenario:=/path/to/scenario.yaml
     It needs odometry (nav_msgs/Odometry) and a raw IMU (sensor_msgs/Imu, specific force and
     angular rate) whose mounting is in tf (base_frame -> the message's frame_id, e.g. from
     robot_state_publisher; samples are rejected until it is), and drives cmd_vel.
     The reference is one of: a reference-only file (reference:=, a `reference` section and
     nothing of the simulation, e.g. config/references/l_turn.yaml), the `reference` section of
     a scenario file (scenario:=), both starting at the first odometry message with a nonzero
     stamp on time against the clock; or a nav_msgs/Path topic (reference_topic:=): timed (its
     stamps) or untimed (a planner's: all stamps equal), time-parameterised within path_max_*
     and the command limits below, starting at the first control step after it arrives
     (docs/ros.md "Planner paths").
     Command limits (diff_drive_controller's names) for the default robot
     (config/robots/default.yaml: wheels 0.075 m, 15 rad/s = 1.125 m/s, track 0.34 m): 1.0 m/s
     forward, 0.3 m/s back, 1.5 m/s^2, 3 rad/s, 6 rad/s^2; a pose jump or a tracking error
     beyond 1 m / 90 deg stops the robot (ERROR); at the end of the reference it stops and
     cmd_vel goes quiet after 0.5 s (docs/ros.md). -->
<launch>
  <arg name="scenario" default=""/>             <!-- one of scenario, reference, reference_topic -->
  <arg name="reference" default=""/>            <!-- a reference-only file -->
  <arg name="reference_topic" default=""/>      <!-- nav_msgs/Path, timed or untimed -->
  <arg name="path_max_velocity" default="0.3"/>   <!-- [m/s] untimed paths -->
  <arg name="path_max_curvature" default="2.0"/>  <!-- [1/m] corner fillets (radius 0.5 m) -->
  <arg name="controller" default="lpv"/>
  <arg name="gains" default=""/>                <!-- empty: paper.yaml (lpv), linear.yaml (linear) -->
  <arg name="estimator" default="kf"/>
  <arg name="tilt_mode" default="feedforward"/>
  <arg name="max_tilt_deg" default="60"/>
  <arg name="kalman_q" default="0.01"/>
  <arg name="kalman_r" default="0"/>            <!-- 0: (accel_noise_std / g)^2 of the scenario -->
  <arg name="control_rate" default="100"/>
  <arg name="odom_timeout" default="0.1"/>
  <arg name="imu_timeout" default="0.1"/>
  <arg name="accel_range" default="156.9064"/>  <!-- [m/s^2] 16 g: beyond, a sample is rejected -->
  <arg name="gyro_range" default="34.906585"/>  <!-- [rad/s] 2000 deg/s -->
  <arg name="odom" default="odom"/>
  <arg name="imu" default="imu/data_raw"/>
  <arg name="cmd_vel" default="cmd_vel"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="imu_frame" default="imu_link"/>     <!-- when an IMU message's frame_id is empty -->
  <arg name="tf_timeout" default="2.0"/>        <!-- [s] waited at start for the IMU mounting -->
  <arg name="max_velocity" default="1.0"/>      <!-- [m/s] linear/x -->
  <arg name="min_velocity" default="-0.3"/>     <!-- [m/s] linear/x, reversing -->
  <arg name="max_acceleration" default="1.5"/>  <!-- [m/s^2] linear/x, both ways -->
  <arg name="max_angular_velocity" default="3.0"/>      <!-- [rad/s] angular/z, both ways -->
  <arg name="max_angular_acceleration" default="6.0"/>  <!-- [rad/s^2] angular/z -->
  <arg name="max_tracking_error" default="1.0"/>  <!-- [m] |(e1, e2)| beyond: stop (0: off) -->
  <arg name="max_heading_error" default="1.5708"/>  <!-- [rad] |e3| beyond: stop (0: off) -->
  <arg name="on_reference_end" default="stop"/>   <!-- stop (then quiet) | hold -->
  <arg name="end_stop_duration" default="0.5"/>   <!-- [s] of zero cmd_vel before going quiet -->

  <!-- clear_params: a parameter an earlier launch left on the master (sim.launch's ~sync_imu,
       ~scenario) is not taken into this run -->
  <node pkg="lpv_tracker" type="lpv_tracker_controller" name="lpv_tracker_controller"
        output="screen" required="true" clear_params="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="reference_file" value="$(arg reference)"/>
    <param name="reference_topic" value="$(arg reference_topic)"/>
    <param name="path_max_velocity" value="$(arg path_max_velocity)"/>
    <param name="path_max_curvature" value="$(arg path_max_curvature)"/>
    <param name="controller" value="$(arg controller)"/>
    <param name="gains" value="$(arg gains)"/>
    <param name="estimator" value="$(arg estimator)"/>
    <param name="tilt_mode" value="$(arg tilt_mode)"/>
    <param name="max_tilt_deg" value="$(arg max_tilt_deg)"/>
    <param name="kalman_q" value="$(arg kalman_q)"/>
    <param name="kalman_r" value="$(arg kalman_r)"/>
    <param name="control_rate" value="$(arg control_rate)"/>
    <param name="odom_timeout" value="$(arg odom_timeout)"/>
    <param name="imu_timeout" value="$(arg imu_timeout)"/>
    <param name="accel_range" value="$(arg accel_range)"/>
    <param name="gyro_range" value="$(arg gyro_range)"/>
    <param name="trigger" value="timer"/>
    <param name="initial_pitch_source" value="accel"/>  <!-- the robot starts at rest -->
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="imu_frame" value="$(arg imu_frame)"/>
    <param name="tf_timeout" value="$(arg tf_timeout)"/>
    <param name="linear/x/has_velocity_limits" value="true"/>
    <param name="linear/x/max_velocity" value="$(arg max_velocity)"/>
    <param name="linear/x/min_velocity" value="$(arg min_velocity)"/>
    <param name="linear/x/has_acceleration_limits" value="true"/>
    <param name="linear/x/max_acceleration" value="$(arg max_acceleration)"/>
    <param name="angular/z/has_velocity_limits" value="true"/>
    <param name="angular/z/max_velocity" value="$(arg max_angular_velocity)"/>
    <param name="angular/z/has_acceleration_limits" value="true"/>
    <param name="angular/z/max_acceleration" value="$(arg max_angular_acceleration)"/>
    <param name="max_tracking_error" value="$(arg max_tracking_error)"/>
    <param name="max_heading_error" value="$(arg max_heading_error)"/>
    <param name="on_reference_end" value="$(arg on_reference_end)"/>
    <param name="end_stop_duration" value="$(arg end_stop_duration)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="imu/data_raw" to="$(arg imu)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
