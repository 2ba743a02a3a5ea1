# Default simulated robot: a small differential-drive robot (6.8 kg, 0.42 m long) with two
# driven wheels at the rear and a ball caster at the front, able to climb and descend 30 deg.
#
# Keys (all required; SI units; base_link = the ground point under the wheel-axle midpoint,
# FLU: x forward, y left, z up):
# (each value has a range of "what ODE handles", e.g. chassis.mass >= 0.1 kg, lengths <= 100 m:
#  docs/outputs.md "Robot and scenario files: bounds")
#   name                 free text
#   chassis.mass         chassis mass [kg] (everything but the wheels)
#   chassis.size         chassis box [length, width, height] [m]
#   chassis.center       box centre in base_link [m]; its bottom must clear the ground
#   chassis.com          chassis centre of mass in base_link [m] (inside the box); a low CoM
#                        (battery on the floor plate) is what lets it take 30 deg slopes
#   wheels.radius        wheel radius [m]; collision shape is a sphere of this radius
#   wheels.width         wheel width [m] (inertia of a solid disc only)
#   wheels.mass          mass of one wheel [kg]
#   wheels.track         wheel separation, centre to centre [m]
#   wheels.max_torque    motor torque limit of each wheel [N m] (ODE dParamFMax)
#   wheels.max_speed     wheel speed targets are clamped to +- this [rad/s]
#   wheels.max_acceleration  the motor setpoint slews towards the target at most this fast
#                        [rad/s^2] (a motor driver's speed ramp)
#   wheels.friction      tyre Coulomb coefficient; a contact uses min(tyre, surface)
#   caster.radius        ball caster radius [m]
#   caster.position      caster contact point [x, y] in base_link [m]
#   caster.friction      caster Coulomb coefficient (0 = ideal ball / swivel caster)
#   contact.stiffness    contact stiffness of every robot-terrain contact [N/m]
#   contact.damping      contact damping [N s/m]
#
# Slope margins (sim::slope_margins(), checked by tests/sim/test_plant_physics.cpp):
#   total mass 6.8 kg, robot CoM at x = 0.055 m ahead of the axle, h = 0.062 m high,
#   caster 0.33 m ahead of the axle. On a 30 deg slope, driving straight:
#   - wheel torque needed 6.8 * 9.81 * sin30 * 0.075 / 2 = 1.25 N m per wheel vs the 3.0 N m
#     limit (x2.4); up the ramp the robot can still accelerate at ~3 m/s^2 (traction-limited);
#   - friction needed: tan30 = 0.577 if the wheels carried all the weight, but the caster
#     carries part of it: mu >= 0.613 climbing (caster uphill) and mu >= 0.796 descending
#     (caster downhill, load moves onto it) vs tyre/surface mu = 1.0 (x1.63 and x1.26);
#   - tipping backwards onto the axle side starts at atan(0.055 / 0.062) = 41.5 deg.
#   Ground clearance 0.04 m: creases up to ~20 deg are taken directly; 30 deg ramps need
#   15 deg transition sections at least as long as the wheelbase (the scenarios use 0.4 m).
name: default
chassis:
  mass: 6.0
  size: [0.42, 0.18, 0.07]
  center: [0.15, 0.0, 0.075]
  com: [0.0623, 0.0, 0.0603]
wheels:
  radius: 0.075
  width: 0.03
  mass: 0.4
  track: 0.34
  max_torque: 3.0
  max_speed: 15.0
  max_acceleration: 40.0
  friction: 1.0
caster:
  radius: 0.03
  position: [0.33, 0.0]
  friction: 0.0
contact:
  stiffness: 2.0e5
  damping: 1.0e3
