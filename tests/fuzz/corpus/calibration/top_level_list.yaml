# expect: (file)
- kalman
