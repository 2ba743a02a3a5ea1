<?xml version="1.0"?>
<!-- The ODE plant of a scenario and the tracking controller, in simulated time.
       roslaunch lpv_tracker sim.launch scenario:=$PWD/config/scenarios/paper_curve.yaml
     (file paths absolute: the nodes run in ~/.ros)
     mode:=lockstep  the plant waits for each cmd_vel (deterministic, faster than real time);
     mode:=realtime  one control period per wall period.
     record:=true    the plant records the run into bag:=FILE (every message of odom, imu/data_raw,
                     ground_truth/odom, joint_states, tf, tf_static, clock, plant_truth, cmd_vel,
                     tracking_status, diagnostics (both nodes'), reference_path; lossless at any
                     speed, see ros/src/run_recorder.hpp); rviz:=true opens rviz.
     odom_source:=wheels|wheels_tilt  odom from the simulated wheel odometry (lpv_sim's pose
                     sources odometry | odometry-tilt) instead of the truth; ground_truth/odom
                     always has the truth.
     publish_tf:=false  the plant leaves odom -> base_link to another node (robot_localization). -->
<launch>
  <arg name="scenario" default="$(find lpv_tracker)/config/scenarios/paper_ramps.yaml"/>
  <arg name="controller" default="lpv"/>
  <arg name="gains" default=""/>                <!-- empty: paper.yaml (lpv), linear.yaml (linear) -->
  <arg name="estimator" default="kf"/>
  <!-- the inclination filter without the odometry's speed; omega as the body z rate; the IMU
       mounting calibration of lpv_calibrate (lpv_sim's options of the same names) -->
  <arg name="inclination_no_odometry" default="false"/>
  <arg name="body_rate" default="false"/>
  <arg name="calibration" default=""/>
  <arg name="tilt_mode" default="feedforward"/>
  <arg name="mode" default="realtime"/>
  <arg name="seed" default="-1"/>               <!-- -1: the scenario's -->
  <arg name="duration" default="0"/>            <!-- [s], 0: the scenario's -->
  <arg name="reference_topic" default=""/>      <!-- nav_msgs/Path (timed or untimed) instead of the scenario's reference -->
  <arg name="record" default="false"/>
  <arg name="bag" default="/tmp/lpv_tracker.bag"/>
  <arg name="rviz" default="false"/>
  <arg name="stats_file" default=""/>
  <arg name="imu_timeout" default="0.1"/>       <!-- stale IMU: zero cmd_vel (lpv_sim coasts) -->
  <arg name="odom_timeout" default="0.1"/>
  <arg name="on_reference_end" default="hold"/>  <!-- hold (as lpv_sim) | stop -->
  <!-- the plausibility gate, off as in lpv_sim (controller.launch: 1.0 m, 1.5708 rad): beyond
       either bound the controller stops the robot and a FollowPath goal ends aborted -->
  <arg name="max_tracking_error" default="0"/>  <!-- [m] |(e1, e2)| beyond: stop (0: off) -->
  <arg name="max_heading_error" default="0"/>   <!-- [rad] |e3| beyond: stop (0: off) -->
  <arg name="start_delay" default="0.0"/>       <!-- [s] wall time before the first state -->
  <arg name="end_delay" default="0.5"/>         <!-- [s] wall time the plant lingers at the end -->
  <!-- lockstep: at most this many simulated seconds per wall second, e.g. to watch in rviz;
       0 = as fast as the nodes go (recording needs no limit) -->
  <arg name="max_rate_factor" default="0.0"/>
  <arg name="odom_source" default="truth"/>     <!-- truth | wheels | wheels_tilt -->
  <arg name="publish_tf" default="true"/>       <!-- the plant's odom -> base_link -->

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find lpv_tracker)/ros/urdf/lpv_robot.urdf"/>

  <!-- clear_params: a parameter an earlier launch left on the master (~bag, ~sync_imu, the
       limits) is not taken into this run -->
  <node pkg="lpv_tracker" type="lpv_tracker_plant" name="lpv_tracker_plant" output="screen"
        required="$(eval not arg('rviz'))" clear_params="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="start_delay" value="$(arg start_delay)"/>
    <param name="end_delay" value="$(arg end_delay)"/>
    <param name="max_rate_factor" value="$(arg max_rate_factor)"/>
    <param name="stats_file" value="$(arg stats_file)"/>
    <param name="odom_source" value="$(arg odom_source)"/>
    <param name="publish_tf" value="$(arg publish_tf)"/>
    <!-- the wheel tf: the plant's, or robot_state_publisher's with rviz (not both) -->
    <param name="publish_wheel_tf" value="$(eval not arg('rviz'))"/>
    <param if="$(arg record)" name="bag" value="$(arg bag)"/>
  </node>

  <node pkg="lpv_tracker" type="lpv_tracker_controller" name="lpv_tracker_controller"
        output="screen" required="true" clear_params="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="controller" value="$(arg controller)"/>
    <param name="gains" value="$(arg gains)"/>
    <param name="estimator" value="$(arg estimator)"/>
    <param name="inclination_no_odometry" value="$(arg inclination_no_odometry)"/>
    <param name="body_rate" value="$(arg body_rate)"/>
    <param name="calibration" value="$(arg calibration)"/>
    <param name="tilt_mode" value="$(arg tilt_mode)"/>
    <!-- one step per odometry message once the IMU sample of that instant is in; the robot
         starts at rest at the pitch the odometry reports (as lpv_sim's estimators do) -->
    <param name="trigger" value="odom"/>
    <param name="sync_imu" value="true"/>
    <param name="initial_pitch_source" value="odom"/>
    <param name="queue_size" value="10000"/>
    <param name="reference_topic" value="$(arg reference_topic)"/>
    <param name="imu_timeout" value="$(arg imu_timeout)"/>
    <param name="odom_timeout" value="$(arg odom_timeout)"/>
    <!-- as lpv_sim: after the reference's end, control towards its end pose (hold); no command
         limits, and the gate off unless given (the paper reproduction) -->
    <param name="on_reference_end" value="$(arg on_reference_end)"/>
    <param name="max_tracking_error" value="$(arg max_tracking_error)"/>
    <param name="max_heading_error" value="$(arg max_heading_error)"/>
  </node>

  <!-- rviz:=true needs the Debian packages rviz and ros-robot-state-publisher
       (LPV_WITH_RVIZ=1 scripts/setup.sh) and a display; closing rviz ends the launch, and rviz
       keeps the last frame up after the run (the plant is then not required). Without a
       display rviz stops ("could not connect to display") and the launch with it. -->
  <group if="$(arg rviz)">
    <!-- a missing package stops the launch here ("Resource not found: rviz") instead of
         leaving it running without its required rviz -->
    <arg name="rviz_installed" value="$(find rviz)"/>
    <arg name="robot_state_publisher_installed" value="$(find robot_state_publisher)"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"
          clear_params="true"/>
    <node pkg="lpv_tracker" type="terrain_markers.py" name="terrain_markers" clear_params="true">
      <param name="scenario" value="$(arg scenario)"/>
    </node>
    <node pkg="rviz" type="rviz" name="rviz" required="true" output="screen" clear_params="true"
          args="-d $(find lpv_tracker)/ros/rviz/sim.rviz"/>
  </group>
</launch>
