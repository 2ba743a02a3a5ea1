# A straight traverse across a 20 deg side slope: a plane rising along +y (x -0.5..3.5,
# y -1..1), the robot starts on it at (0, 0) heading +x and drives 3 m along x at v_r0 = 0.3 m/s
# with roll 20 deg and pitch 0. Friction 1.0 > tan(20 deg) = 0.36: the wheels must not slide
# down the slope.
#
# Keys: see the comment block of paper_ramps.yaml (same schema).
robot: ../robots/default.yaml
duration: 11.0
seed: 5
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [1.5, -1.0, 0.0]           # entry edge along x at y = -1, rising along +y
      heading_deg: 90.0
      width: 4.0
      sections:
        - {length: 2.0, slope_deg: 20.0}
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 0.0
  segments:
    - {type: line, length: 3.0, v_r0: 0.30}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
