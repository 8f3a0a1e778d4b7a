# Paper IV-C, larger indoor data set: the 31-scan corridor (preset corridor_31), δ = 0.10 m.
features:
  delta_m: 0.10
learning:
  max_candidates: 500
  candidates_per_round: 1
likelihood:
  lambda: 1.0
  criterion: "bic"
reduction:
  enabled: true
