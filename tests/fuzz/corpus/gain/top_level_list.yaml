# expect: (file)
- 0.2
- 0.5
