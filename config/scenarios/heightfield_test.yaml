# Short heightfield scenario for fast tests (~7 s of simulated time): a 2 m line at 0.3 m/s
# over a 5 cm bump read from a tiny PGM grid (config/terrain/test_bump.pgm, 0.8 m x 0.6 m,
# 0.1 m cells, steepest 11.3 deg), the robot starting 2 cm left of the reference.
#
# Keys: see the comment block of paper_ramps.yaml (same schema); terrain.heightfield in
# docs/outputs.md (Scenario files).
robot: ../robots/default.yaml
duration: 7.5
seed: 5
rates:
  physics_dt: 0.001
  control_dt: 0.01
initial_offset: {x: 0.0, y: 0.02, psi_deg: 0.0}
terrain:
  ground_friction: 1.0
  heightfield:
    origin: [0.6, -0.3]               # sample (0, 0): x 0.6..1.4, y -0.3..0.3 [m]
    cell: 0.1                         # [m]
    max_slope_deg: 15.0               # stated bound, checked at load
    file: ../terrain/test_bump.pgm    # relative to this file
    height_scale: 0.005               # [m] per grey level
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 0.5
  segments:
    - {type: line, length: 2.0, v_r0: 0.30}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
