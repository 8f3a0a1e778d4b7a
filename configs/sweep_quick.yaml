# A 2 × 2 sweep on the tiny preset, for the tests and for trying the command (seconds).
input: preset:tiny
set: ["learning.max_candidates=30"]
grid:
  features.delta_m: [0.08, 0.12]
  likelihood.lambda: [1, 2]
