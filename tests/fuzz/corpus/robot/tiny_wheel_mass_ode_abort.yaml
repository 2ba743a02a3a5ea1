# expect: wheels.mass
name: default
chassis:
  mass: 6.0
  size: [0.42, 0.18, 0.07]
  center: [0.15, 0.0, 0.075]
  com: [0.0623, 0.0, 0.0603]
wheels:
  radius: 0.075
  width: 0.03
  mass: 1.0e-200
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
