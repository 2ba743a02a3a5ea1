# expect: (file)
: [
