# The δ × λ sweep of the issue: word radius δ against the σ factor λ on corridor_person, the
# paper's single-scene experiment (IV-A) otherwise. 16 points, each learn + reduce + evaluate.
#   build/recur3d sweep --config configs/sweep_delta_lambda.yaml --out results/sweeps/delta_lambda
input: preset:corridor_person
base: paper_single_scene.yaml
grid:
  features.delta_m: [0.05, 0.10, 0.15, 0.20]
  likelihood.lambda: [0.5, 1, 2, 4]
