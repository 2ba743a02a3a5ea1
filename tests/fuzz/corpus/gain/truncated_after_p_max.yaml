# expect: K0
source: "published"
p_min: 0.2
p_max: 0.5
