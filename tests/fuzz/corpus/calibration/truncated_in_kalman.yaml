# expect: kalman.initial_bias
kalman:
  q: 0.0123
  r: 0.00041
