# expect: (file)
- robot
- duration
