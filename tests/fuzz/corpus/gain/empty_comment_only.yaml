# expect: (file)
