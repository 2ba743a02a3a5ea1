# Fault: a push twice as large as paper_ramps' (90 N instead of 45 N for 0.2 s, sideways on
# the chassis front) on a flat straight line at t = 6 s, 20 s in all.
# Expectation: no NaN, the robot stays upright and on its wheels, and it recovers: |e1|, |e2|
# < 0.02 m and |e3| < 0.02 rad for 2 s within 6 s of the end of the push
# (metrics.json: recovery_time); the peak cross-track error stays below 0.6 m (measured 0.49-0.50 m).
robot: ../../robots/default.yaml
duration: 20.0
seed: 1
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 1.0
  segments:
    - {type: line, length: 4.0, v_r0: 0.35}
    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.25}
    - {type: line, length: 2.5, v_r0: 0.40}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
disturbances:
  - {type: force, time: 6.0, force: [0.0, 90.0, 0.0], duration: 0.2, frame: body, point: [0.30, 0.0, 0.08]}
