# expect: (file)
region:
	strip_h: -1.7
