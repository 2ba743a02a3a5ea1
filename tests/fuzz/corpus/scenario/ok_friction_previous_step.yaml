# expect: ok
robot: ../../../../config/robots/default.yaml
duration: 11.5
seed: 7
physics:
  friction_normal: previous_step
rates:
  physics_dt: 0.001
  control_dt: 0.01
initial_offset: {x: 0.0, y: 0.03, psi_deg: 3.0}
terrain:
  ground_friction: 1.0
  strips:
    - start: [0.4, 0.0, 0.0]
      heading_deg: 0.0
      width: 1.0
      sections:
        - {length: 0.4, slope_deg: 15.0}
        - {length: 0.3, slope_deg: 0.0}
        - {length: 0.4, slope_deg: -15.0}
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 0.5
  segments:
    - {type: line, length: 2.0, v_r0: 0.40}
    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.30}
    - {type: line, length: 0.8, v_r0: 0.25}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
disturbances:
  - {type: impulse, time: 8.5, impulse: [0.0, 2.0, 0.0], frame: body, point: [0.30, 0.0, 0.08]}
  - {type: force, time: 2.0, force: [0.0, 10.0, 0.0], duration: 0.2}
