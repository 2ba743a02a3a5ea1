# Paper experiment 2 (section 5, figs. 10-12): two straight lines and a curve, with tilt
# variations: a gentle 10 deg hump on line 1 (driven at v_r0 = 0.45 m/s, compensated 0.457),
# a half-circle of radius 1 m on flat ground, and a steeper 20 deg hump on line 2 (driven at
# v_r0 = 0.25 m/s, compensated 0.266). The compensated speed stays inside [0.2, 0.5] m/s.
#
# Top-down layout (x east, y north, metres):
#   line 1  y = 0,   x 0 -> 4.0   : hump from x = 0.8: +10 deg 1.0 m, top 0.5 m, -10 deg 1.0 m
#   arc     centre (4.0, 1.0), 180 deg left, flat ground
#   line 2  y = 2.0, x 4.0 -> 0.0 : hump from x = 3.2: +20 deg 0.8 m, top 0.6 m, -20 deg 0.8 m
# 20 deg creases need no transition sections for the 0.04 m chassis clearance.
#
# Keys: see the comment block of paper_ramps.yaml (same schema).
robot: ../robots/default.yaml
duration: 37.0
seed: 2
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [0.8, 0.0, 0.0]
      heading_deg: 0.0
      width: 1.2
      sections:
        - {length: 1.0, slope_deg: 10.0}
        - {length: 0.5, slope_deg: 0.0}
        - {length: 1.0, slope_deg: -10.0}
    - start: [3.2, 2.0, 0.0]
      heading_deg: 180.0
      width: 1.2
      sections:
        - {length: 0.8, slope_deg: 20.0}
        - {length: 0.6, slope_deg: 0.0}
        - {length: 0.8, slope_deg: -20.0}
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 1.0
  segments:
    - {type: line, length: 4.0, v_r0: 0.45}
    - {type: arc, radius: 1.0, angle_deg: 180.0, v_r0: 0.30}
    - {type: line, length: 4.0, v_r0: 0.25}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
