# Paper IV-C, 360° outdoor data set (preset campus_360; also the KITTI scans), δ = 0.25 m.
features:
  delta_m: 0.25
learning:
  max_candidates: 500
  candidates_per_round: 1
likelihood:
  lambda: 1.0
  criterion: "bic"
reduction:
  enabled: true
