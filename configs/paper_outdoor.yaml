# Paper IV-C, 360° outdoor data set (preset campus_360; also the KITTI scans), δ = 0.25 m.
# The paper's procedure pinned key by key, so that a change of the defaults cannot move these
# runs (the defaults are the best measured mode; this file stays the paper's).
features:
  delta_m: 0.25
words:
  thin_to_epsilon: false
  smooth_radius_factor: 0.0
  max_points: 0
model:
  max_descriptor_distance: 0.0
reconstruction:
  epsilon_m: 0.0
learning:
  max_candidates: 500
  candidates_per_round: 1
  patience: 0
  min_candidate_support: 0
likelihood:
  lambda: 1.0
  sigma_alpha: "coarser"
  window_sigmas: 3.0
  floor_shift_nats: 0.0
  criterion: "bic"
refinement:
  iterations: 0
reduction:
  enabled: true
  hold_m_fixed: false
