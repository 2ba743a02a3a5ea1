# expect: region.cone_deg
source: "published"
p_min: 0.2
p_max: 0.5
K0: [[2.85, 0.0, 0.0], [0.0, 41.54, 4.66]]
K1: [[0.0, 0.0, 0.0], [0.0, -4.37, 7.38]]
region:
  strip_h: -1.7
  disk_r: 5.0
