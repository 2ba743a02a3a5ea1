# A closed loop over rolling hills with slopes up to 25 deg, on a heightfield: the oval of
# rolling_hills.yaml (two 7.6 m lines along x, y = 0 and y = 1, joined by 0.5 m half circles on
# flat ground) over two smooth ridges read from config/terrain/rolling_hills.csv (the formula is
# in its header). The ridges are raised cosines, 1.8 m and 1.6 m across at their foot, 0.256 m
# and 0.178 m high, steepest 25 and 20 deg, oblique to the path (0.3 m in x per m in y), so
# each line meets them at up to 24.1 deg of pitch with up to 7.6 deg of roll, and no crease.
# v_r0 = 0.4 m/s: 0.4 / cos 24.1 = 0.44 stays inside the LPV polytope [0.2, 0.5]. The grid
# (x 0.6..7.0, y -0.7..1.7) leaves 0.7 m beside each line. The loop ends where it started.
#
# Keys: see the comment block of paper_ramps.yaml (same schema); terrain.heightfield in
# docs/outputs.md (Scenario files).
robot: ../robots/default.yaml
duration: 46.0
seed: 11
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  heightfield:
    origin: [0.6, -0.7]                 # sample (0, 0) [m]
    cell: 0.05                          # [m]: 129 x 49 samples
    max_slope_deg: 25.0                 # stated bound (steepest triangle 24.97 deg), checked
    file: ../terrain/rolling_hills.csv  # relative to this file
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 0.0
  segments:
    - {type: line, length: 7.6, v_r0: 0.40}
    - {type: arc, radius: 0.5, angle_deg: 180.0, v_r0: 0.40}
    - {type: line, length: 7.6, v_r0: 0.40}
    - {type: arc, radius: 0.5, angle_deg: 180.0, v_r0: 0.40}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
