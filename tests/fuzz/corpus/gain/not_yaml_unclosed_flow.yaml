# expect: (file)
source: "published"
p_min: 0.2
p_max: 0.5
K0: [[2.85, 0.0, 0.0], [0.0, 