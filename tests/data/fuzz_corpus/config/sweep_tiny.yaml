# A 2 × 2 sweep on the tiny preset with a small budget, for tests/pipeline/sweep_test.cpp.
input: preset:tiny
set: ["learning.max_candidates=12"]
grid:
  features.delta_m: [0.08, 0.12]
  likelihood.lambda: [1, 2]
