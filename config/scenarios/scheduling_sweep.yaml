# Scheduling test (issue 17 part 3): the feedforward speed sweeps the whole LPV polytope
# p = v_r in [0.2, 0.5] m/s, on flat ground, while turning and on slopes, so a fixed gain designed
# at one point of the polytope meets the far end of it. Compared by tools/reproduce.py's
# scheduling stage (docs/experiments.md "Scheduling"): LPV against fixed gains designed at p_min,
# at the midpoint and at p_max (config/gains/linear_pmin.yaml, linear.yaml, linear_pmax.yaml).
#
# Top-down layout (x east, y north, metres):
#   line 1  y = 0,   x 0 -> 2      : v_r0 0.20
#   line 2  y = 0,   x 2 -> 4      : v_r0 0.49  (sweep up at x = 2, flat, straight)
#   S-bend  R = 3, +30 then -30 deg: v_r0 0.49, then 0.20 (sweep down while turning,
#                                    x 4 -> 7, y 0 -> 0.804)
#   line 3  y = 0.804, x 7 -> 9    : v_r0 0.20
#   arc     centre (9, 1.404)      : v_r0 0.30, 180 deg left (sweeps 0.2 -> 0.3 -> 0.2 at its ends)
#   line 4  y = 2.004, x 9 -> 6.4  : v_r0 0.20  (flat to x = 8, the 15 deg climb from x = 8)
#   line 5  x 6.4 -> 2.2           : v_r0 0.47  (sweep up at x = 6.4 half-way up the climb,
#                                                plateau x 5.2 -> 4.2, descent from x = 4.2)
#   line 6  x 2.2 -> -1            : v_r0 0.20  (sweep down at x = 2.2 half-way down the
#                                                descent, flat from x = 0.6)
# On the 15 deg hill v_r = v_r0 / cos 15 deg: 0.207 -> 0.487 m/s. The tops stay below p_max so
# that the pitch estimate's noise does not push v_r out of the polytope (where p is clamped).
# The hill has 0.4 m 7.5 deg transitions at each crease (> the 0.33 m wheelbase).
# speed_transition_time 3 s: each sweep is a smooth ramp across the polytope, centred on its
# join. No push: the comparison is about scheduling alone. Keys: paper_ramps.yaml.
robot: ../robots/default.yaml
duration: 79.0
seed: 1
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [8.0, 2.004, 0.0]           # the hill on the way back, heading -x
      heading_deg: 180.0
      width: 1.4
      sections:
        - {length: 0.4, slope_deg: 7.5}
        - {length: 2.4, slope_deg: 15.0}
        - {length: 0.4, slope_deg: 7.5}
        - {length: 1.0, slope_deg: 0.0}
        - {length: 0.4, slope_deg: -7.5}
        - {length: 2.4, slope_deg: -15.0}
        - {length: 0.4, slope_deg: -7.5}
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 3.0
  segments:
    - {type: line, length: 2.0, v_r0: 0.20}
    - {type: line, length: 2.0, v_r0: 0.49}
    - {type: arc, radius: 3.0, angle_deg: 30.0, v_r0: 0.49}
    - {type: arc, radius: 3.0, angle_deg: -30.0, v_r0: 0.20}
    - {type: line, length: 2.0, v_r0: 0.20}
    - {type: arc, radius: 0.6, angle_deg: 180.0, v_r0: 0.30}
    - {type: line, length: 2.6, v_r0: 0.20}
    - {type: line, length: 4.2, v_r0: 0.47}
    - {type: line, length: 3.2, v_r0: 0.20}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
