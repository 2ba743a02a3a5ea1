# The flat-ground counterpart of arc_on_plane_20/30.yaml: the same circle (radius 0.5 m, left,
# v_r0 = 0.3 m/s, starting at (1.5, -0.5) heading +x) on the ground plane. Its rms e2 is the
# yardstick of the slope target (docs/experiments.md "Slopes").
#
# Keys: see the comment block of paper_ramps.yaml (same schema).
robot: ../robots/default.yaml
duration: 11.0
seed: 3
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
reference:
  start: {x: 1.5, y: -0.5, psi_deg: 0.0}
  speed_transition_time: 0.0
  segments:
    - {type: arc, radius: 0.5, angle_deg: 360.0, v_r0: 0.30}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
