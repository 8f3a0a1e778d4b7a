# Paper IV-A, scene compression: one indoor scan, δ = 0.10 m, 500 candidates one at a time
# (exactly the paper's procedure). Use with the corridor_person preset:
#   build/recur3d simulate --preset corridor_person --out cp.h5
#   build/recur3d learn --config configs/paper_single_scene.yaml --input cp.h5 --out cp_model.h5
# The paper's procedure pinned key by key, so that a change of the defaults cannot move these
# runs (the defaults are the best measured mode; this file stays the paper's).
features:
  delta_m: 0.10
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
