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

  <!-- Every key is a rosdep key of ros/rosdistro's rosdep/base.yaml or rosdep/python.yaml, or
       a ROS package (Debian's rosdep maps those to its own packages, e.g. roscpp to
       libroscpp-dev); tests/python/test_rosdep_keys.py runs `rosdep check` against them. -->
  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend>cmake</buildtool_depend>
  <buildtool_depend>pkg-config</buildtool_depend>  <!-- finds ODE -->

  <!-- C++ libraries of the core, the loaders, the plant and the apps -->
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>opende</depend>                     <!-- ODE (Debian libode-dev, with its runtime) -->
  <depend>libceres-dev</depend>               <!-- lpv_calibrate (LPV_TRACKER_CALIB) -->
  <build_depend>cli11</build_depend>          <!-- header-only: the apps' command lines -->
  <build_depend>nlohmann-json-dev</build_depend>  <!-- header-only: metrics.json, stats files -->
  <build_depend>libboost-dev</build_depend>   <!-- boost/make_shared.hpp (ros/src/run_recorder.hpp) -->

  <!-- The nodes (ros/CMakeLists.txt's find_package(catkin COMPONENTS ...)) -->
  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>actionlib</depend>                <!-- the follow_path action server -->
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>      <!-- the controller's ~tuning server -->
  <depend>rosgraph_msgs</depend>
  <depend>visualization_msgs</depend>        <!-- the plant's terrain_heightfield marker -->
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- Run time: launch files, the rviz helper ros/scripts/terrain_markers.py (visualization_msgs,
       a <depend> above) and the installed bag tools (bag_metrics.py, bag_to_imu_csv.py:
       rosbag's Python API, LZ4 bags) -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>roslz4</exec_depend>
  <!-- Optional: only sim.launch rviz:=true needs them (rosdep install can skip the two keys,
       docs/ros.md "Install") -->
  <exec_depend>rviz</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>

  <!-- GoogleTest; Debian's rosdep maps the catkin key to libgtest-dev and libgmock-dev -->
  <test_depend>gtest</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
