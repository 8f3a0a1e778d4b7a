# Every key of recur3d's config with its default (equal to the struct defaults in code;
# tests/pipeline/config_test.cpp checks that). Copy a section into an experiment's YAML to
# change it; keys a file leaves out keep these values.
seed: 1
input:
  format: "auto"
  unit_scale: 0.0
  min_range_m: 0.0
  max_range_m: 0.0
  alpha_h_deg: 0.0
  alpha_v_deg: 0.0
  drop_duplicates: true
  pose: "pose"
