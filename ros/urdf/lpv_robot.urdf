<?xml version="1.0"?>
<!-- The default simulated robot (config/robots/default.yaml) for robot_state_publisher and rviz:
     base_link on the ground under the axle midpoint (FLU), chassis box, two driven wheels
     (joints left_wheel_joint / right_wheel_joint, + = forward, as joint_states reports them) and
     a ball caster. imu_link comes from the plant node's static tf (the scenario's IMU mount). -->
<robot name="lpv_robot">
  <material name="deck"><color rgba="0.2 0.4 0.8 1"/></material>
  <material name="tyre"><color rgba="0.1 0.1 0.1 1"/></material>

  <link name="base_link"/>

  <link name="chassis">
    <visual>
      <geometry><box size="0.42 0.18 0.07"/></geometry>
      <material name="deck"/>
    </visual>
  </link>
  <joint name="chassis_joint" type="fixed">
    <parent link="base_link"/>
    <child link="chassis"/>
    <origin xyz="0.15 0 0.075"/>
  </joint>

  <link name="left_wheel">
    <visual>
      <origin rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.075" length="0.03"/></geometry>
      <material name="tyre"/>
    </visual>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.17 0.075"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="right_wheel">
    <visual>
      <origin rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.075" length="0.03"/></geometry>
      <material name="tyre"/>
    </visual>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.17 0.075"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="caster">
    <visual>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="tyre"/>
    </visual>
  </link>
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster"/>
    <origin xyz="0.33 0 0.03"/>
  </joint>
</robot>
