# Paper IV-A, scene compression: one indoor scan, δ = 0.10 m, 500 candidates one at a time
# (exactly the paper's procedure). Use with the corridor_person preset:
#   build/recur3d simulate --preset corridor_person --out cp.h5
#   build/recur3d learn --config configs/paper_single_scene.yaml --input cp.h5 --out cp_model.h5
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
