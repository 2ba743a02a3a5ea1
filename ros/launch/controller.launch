<?xml version="1.0"?>
<!-- The tracking controller alone, for a real robot (wall time, REP-105 frames):
       roslaunch lpv_tracker controller.launch scenario:=/path/to/path.yaml odom:=/wheel/odom
     It needs odometry (nav_msgs/Odometry) and a raw IMU (sensor_msgs/Imu, specific force and
     angular rate in a frame whose axes are aligned with base_link) and drives cmd_vel.
     The reference is the `reference` section of a scenario file (docs/design.md section 6); it
     starts at the first odometry message. -->
<launch>
  <arg name="scenario"/>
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
  <arg name="odom" default="odom"/>
  <arg name="imu" default="imu/data_raw"/>
  <arg name="cmd_vel" default="cmd_vel"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="imu_frame" default="imu_link"/>

  <node pkg="lpv_tracker" type="lpv_tracker_controller" name="lpv_tracker_controller"
        output="screen" required="true">
    <param name="scenario" value="$(arg scenario)"/>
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
    <param name="trigger" value="timer"/>
    <param name="initial_pitch_source" value="accel"/>  <!-- the robot starts at rest -->
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="imu_frame" value="$(arg imu_frame)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="imu/data_raw" to="$(arg imu)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
