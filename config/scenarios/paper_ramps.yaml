# Paper experiment 1 (section 5, figs. 4-9): four straight lines joined by short arcs; the robot
# climbs a +30 deg (pi/6) ramp on line 1 onto a plateau, turns on the plateau, descends a
# -30 deg ramp on line 2, and returns on flat ground (lines 3, 4). The base feedforward speed
# v_r0 changes between segments; the tilt-compensated speed v_r0 / cos(theta) stays inside the
# LPV polytope [0.2, 0.5] m/s (0.35 / cos30 = 0.404, 0.40 / cos30 = 0.462). A sideways push on
# the front of the chassis on line 3 (t = 27 s) is the pose disturbance.
#
# Top-down layout (x east, y north, metres; CCW loop):
#   line 1  y = 0,    x 0 -> 3.4   : flat to 1.0, ramp 15/30/15 deg to x = 2.8, plateau
#   arc 1   centre (3.4, 0.5)      : on the plateau (z = 0.7917)
#   line 2  x = 3.9,  y 0.5 -> 3.7 : plateau to 1.1, ramp -15/-30/-15 deg to y = 2.9, flat
#   arc 2, line 3 (y = 4.2, x 3.4 -> 0), arc 3, line 4 (x = -0.5, y 3.7 -> 0.5): flat ground
# Ramps are level across and at least 0.6 m wider than the path on each side; each 30 deg
# section has 15 deg transitions of 0.4 m (> the 0.33 m wheelbase) so the chassis (0.04 m
# ground clearance) clears the creases.
#
# Keys (SI units; angles in degrees only where the key ends in _deg):
# (every value that drives work has a range, e.g. duration [0.001, 3600] s, physics_dt
#  [1e-5, 0.05] s: docs/outputs.md "Robot and scenario files: bounds")
#   robot                          robot file, relative to this file (config/robots/*.yaml)
#   duration                       simulated time [s]
#   seed                           unsigned integer: seeds the IMU noise and ODE
#   rates.physics_dt               ODE step [s] (<= 0.05)
#   rates.control_dt               control period [s], a whole multiple of physics_dt
#   physics.friction_normal (optional)  the normal force N of the friction bound mu N:
#                                  previous_step (default: the contact's force in the previous
#                                  step's solution, converged at 2 ms), lcp (ODE's
#                                  dContactApprox1) or contact_law (the contact's spring-damper
#                                  law at the start of the step); docs/experiments.md
#   initial_offset (optional)      {x, y, psi_deg}: robot start relative to the reference
#                                  start, in its frame (x forward, y left) [m, m, deg]; default 0
#   terrain.ground_friction        Coulomb coefficient of the ground plane z = 0
#   terrain.strips (optional)      list of strips of chained sections:
#     start                        [x, y, z] centre of the strip's entry edge [m]
#     heading_deg                  direction of the strip [deg] (0 = +x, 90 = +y)
#     width                        [m]
#     friction (optional)          default for its sections (default: ground_friction)
#     sections                     list, each continuing where the previous ended:
#       length                     horizontal run [m]
#       slope_deg                  inclination along the heading [deg], + rising, 0 = plateau
#       friction (optional)        Coulomb coefficient of this section (default: the strip's)
#   terrain.heightfield (optional) one grid of heights replacing the ground plane over its
#                                  footprint (docs/outputs.md, "Heightfield terrain"):
#     origin                       [x, y] of sample (0, 0) [m]
#     cell                         sample spacing along x and y [m]
#     max_slope_deg                stated bound on every triangle's inclination [deg], checked
#     heights or file              rows of heights [m], the first row at origin.y, or a .csv
#                                  or .pgm grid file (relative to the scenario file)
#     height_scale                 [m] per file unit (required with .pgm; default 1)
#     friction (optional)          Coulomb coefficient (default: ground_friction)
#   reference.start                {x, y, psi_deg} start pose of the reference [m, m, deg]
#   reference.speed_transition_time  duration of each smooth v_r0 change, centred on the
#                                  segment join [s] (0 = steps)
#   reference.start_stop_time (optional)  duration of the smooth start from rest and stop to
#                                  rest [s]; default 0: the paper's step start and stop
#                                  (docs/experiments.md "Start and stop")
#   reference.segments             list of {type: line, length [m], v_r0 [m/s]} or
#                                  {type: arc, radius [m], angle_deg (+ = left), v_r0 [m/s]};
#                                  v_r0 is the base feedforward ground speed before eq. (11)
#   imu.rate_hz                    sample rate [Hz]; period a whole multiple of physics_dt
#   imu.position                   mount point in base_link [m]
#   imu.mounting_deg (optional)    [roll, pitch, yaw] of the IMU's axes on base_link [deg]
#                                  (docs/design.md section 12.2); default 0: aligned
#   imu.accel_noise_std            white noise per sample [m/s^2]
#   imu.gyro_noise_std             white noise per sample [rad/s]
#   imu.accel_bias                 constant [m/s^2], 3 values
#   imu.gyro_bias                  initial gyro bias [rad/s], 3 values (y = pitch axis, FLU)
#   imu.gyro_bias_random_walk      bias random walk [rad/s/sqrt(s)]
#   disturbances (optional)        list of pushes on the chassis:
#     {type: force, time [s], force [N] (3), duration [s], frame, point} or
#     {type: impulse, time [s], impulse [N s] (3), frame, point};
#     frame (optional) world | body (default world); point (optional) application point in
#     base_link [m] (default: the robot's centre of mass)
#   faults (optional)              list of injected IMU faults (config/scenarios/faults/), each
#                                  starting at time [s] (<= duration):
#     {type: imu_dropout, time [s], duration [s] > 0}: no IMU sample is delivered in
#       [time, time + duration) (the estimators coast, the controller keeps the last pitch);
#     {type: gyro_bias_step, time [s], delta [rad/s] (3, FLU) | delta_y [rad/s]}: the true gyro
#       bias jumps by delta (delta_y: the pitch axis only, FLU y; paper sign = -delta_y) and stays;
#     {type: accel_spike, time [s], magnitude [m/s^2] (3, FLU), rate_hz [1/s], duration [s]}:
#       magnitude is added to the specific force of one sample (the first at or after time), or,
#       with rate_hz and duration (both or neither), to each sample in [time, time + duration)
#       with probability rate_hz / imu.rate_hz (random spikes, their own seeded generator)
#   command_limits (optional)      limits on the controller's command (v, omega) in sim::ClosedLoop
#                                  / lpv_sim, every limit off unless set (the paper scenarios set
#                                  none); ROS diff_drive_controller's keys, under linear.x [m/s,
#                                  m/s^2, m/s^3] and angular.z [rad/s, ...]: has_velocity_limits,
#                                  max_velocity (> 0), min_velocity (<= 0, default -max),
#                                  has_acceleration_limits, max_acceleration (> 0),
#                                  min_acceleration (< 0, default -max), has_jerk_limits,
#                                  max_jerk (> 0); rule: include/lpv_tracker/command_limiter.hpp
#   governor (optional)            the slope speed governor (docs/design.md 3.12), which
#                                  time-scales the reference from the estimated slope; the robot's
#                                  mass, CoM, caster, wheel radius and torque limit come from the
#                                  robot file. enabled (default false; lpv_sim --governor
#                                  overrides), friction (the worst surface's mu, default
#                                  min(wheels.friction, terrain.ground_friction)), torque_margin and
#                                  friction_margin (usable fractions in (0, 1], default 0.9),
#                                  max_acceleration (its own speed changes, default 0.5 m/s^2),
#                                  stop_distance (speed cap: stop within it, default 0.1 m)
robot: ../robots/default.yaml
duration: 47.0
seed: 1
rates:
  physics_dt: 0.001
  control_dt: 0.01
terrain:
  ground_friction: 1.0
  strips:
    - start: [1.0, 0.0, 0.0]            # climb on line 1
      heading_deg: 0.0
      width: 1.2
      sections:
        - {length: 0.4, slope_deg: 15.0}
        - {length: 1.0, slope_deg: 30.0}
        - {length: 0.4, slope_deg: 15.0}
    - start: [2.8, 0.2, 0.79170962]      # plateau: x 2.8..4.5, y -0.7..1.1, z = end of the climb
      heading_deg: 0.0
      width: 1.8
      sections:
        - {length: 1.7, slope_deg: 0.0}
    - start: [3.9, 1.1, 0.79170962]      # descent on line 2
      heading_deg: 90.0
      width: 1.2
      sections:
        - {length: 0.4, slope_deg: -15.0}
        - {length: 1.0, slope_deg: -30.0}
        - {length: 0.4, slope_deg: -15.0}
reference:
  start: {x: 0.0, y: 0.0, psi_deg: 0.0}
  speed_transition_time: 1.0
  segments:
    - {type: line, length: 3.4, v_r0: 0.35}
    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.25}
    - {type: line, length: 3.2, v_r0: 0.40}
    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.25}
    - {type: line, length: 3.4, v_r0: 0.45}
    - {type: arc, radius: 0.5, angle_deg: 90.0, v_r0: 0.25}
    - {type: line, length: 3.2, v_r0: 0.30}
imu:
  rate_hz: 100.0
  position: [0.10, 0.0, 0.11]
  accel_noise_std: 0.15
  gyro_noise_std: 0.002
  accel_bias: [0.0, 0.0, 0.0]
  gyro_bias: [0.0, 0.015, 0.0]
  gyro_bias_random_walk: 2.0e-4
disturbances:
  - {type: force, time: 27.0, force: [0.0, 45.0, 0.0], duration: 0.2, frame: body, point: [0.30, 0.0, 0.08]}
