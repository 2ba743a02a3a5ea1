# expect: ok
kalman:
  q: 0.0123
  r: 0.00041
  initial_bias: -0.0149
