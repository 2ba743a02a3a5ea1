<?xml version="1.0"?>
<package format="3">
  <name>lpv_tracker</name>
  <version>0.1.0</version>
  <description>
    Trajectory tracking for differential-drive robots on slopes: an LPV (gain-scheduled)
    state-feedback controller designed with D-stability LMIs, tilt compensation of the
    feedforward speed, and a Kalman filter fusing accelerometer and gyroscope into pitch.
    Header-only C++17/Eigen core, an ODE plant, ROS 1 nodes and offline Python tools.
  </description>
  <maintainer email="maintainers@lpv-tracker.org">lpv_tracker maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend>cmake</buildtool_depend>

  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>roscpp</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>rosbag</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>std_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_msgs</depend>
  <build_depend>libode-dev</build_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <test_depend>gtest</test_depend>
  <exec_depend>roslaunch</exec_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
