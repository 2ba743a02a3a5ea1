# Fault: a ramp too steep for the motors. The weak-motor robot (config/robots/weak_motors.yaml:
# 1.0 N m per wheel, enough for 23.6 deg) drives at a 15/30 deg ramp; the reference goes up it,
# turns back on a 180 deg arc (radius 0.6 m) and returns on the flat beside the ramp.
# Expectation: the robot stalls on the ramp (the motors at their torque limit); no NaN, the
# command stays bounded by the wheel speed limit (the controllers have no integrator: nothing
# winds up while the error grows); when the reference comes back past it, the robot turns off
# the ramp and tracks again on the flat (errors below 0.05 m / 0.05 rad at the end).
# With the slope speed governor on (lpv_sim --governor on; docs/design.md 3.12), whose model
# gives the weak motors 21.1 deg at the 0.9 torque margin: no stall (a motor at its torque limit
# while the robot stands) longer than 0.5 s; the robot stops on the 15 deg transition and holds
# there (the reference stays stopped while the slope is infeasible), tested by
# tests/sim/test_slope_governor.cpp.
robot: ../../robots/weak_motors.yaml
duration: 30.0
seed: 1
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [1.0, 0.0, 0.0]            # the ramp, y in [-3, 3]: no side edge near the path
      heading_deg: 0.0
      width: 6.0
      sections:
        - {length: 0.4, slope_deg: 15.0}
        - {length: 1.6, slope_deg: 30.0}
governor:
  enabled: false          # the fault run; --governor on for the bound above
  friction: 1.0
  torque_margin: 0.9
  friction_margin: 0.9
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 1.0
  segments:
    - {type: line, length: 2.6, v_r0: 0.3}
    - {type: arc, radius: 0.7, angle_deg: 180.0, v_r0: 0.25}
    - {type: line, length: 4.0, v_r0: 0.3}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
