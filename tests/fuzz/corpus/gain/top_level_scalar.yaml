# expect: (file)
just a string
