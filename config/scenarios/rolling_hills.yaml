# A closed loop over rolling hills with slopes up to 25 deg: an oval (two 7.6 m lines along x,
# y = 0 and y = 1, joined by 0.5 m half circles on flat ground) whose lines both cross two
# ridges, one of 25 deg and one of 20 deg, climbing and descending. The ridges are chained strip
# sections (a piecewise-planar profile, no heightfield): 12.5 / 25 / 12.5 deg and 10 / 20 / 10 deg
# flanks of 0.4-0.6 m (longer than the 0.33 m wheelbase, as paper_ramps' 15 deg transitions) with
# 0.3 m crests. v_r0 = 0.4 m/s: 0.4 / cos 25 = 0.44 stays inside the LPV polytope [0.2, 0.5].
# The strip (y -0.7..1.7) leaves 0.7 m beside each line. The loop ends where it started.
#
# Keys: see the comment block of paper_ramps.yaml (same schema).
robot: ../robots/default.yaml
duration: 46.0
seed: 11
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [1.0, 0.5, 0.0]            # the ridges, x 1.0..7.2, across both lines
      heading_deg: 0.0
      width: 2.4
      sections:
        - {length: 0.4, slope_deg: 12.5}
        - {length: 0.6, slope_deg: 25.0}
        - {length: 0.4, slope_deg: 12.5}
        - {length: 0.3, slope_deg: 0.0}
        - {length: 0.4, slope_deg: -12.5}
        - {length: 0.6, slope_deg: -25.0}
        - {length: 0.4, slope_deg: -12.5}
        - {length: 0.4, slope_deg: 0.0}
        - {length: 0.4, slope_deg: 10.0}
        - {length: 0.4, slope_deg: 20.0}
        - {length: 0.4, slope_deg: 10.0}
        - {length: 0.3, slope_deg: 0.0}
        - {length: 0.4, slope_deg: -10.0}
        - {length: 0.4, slope_deg: -20.0}
        - {length: 0.4, slope_deg: -10.0}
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
