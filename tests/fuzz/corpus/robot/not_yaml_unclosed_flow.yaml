# expect: (file)
name: default
chassis:
  mass: 6.0
  size: [0.42, 