# expect: caster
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
