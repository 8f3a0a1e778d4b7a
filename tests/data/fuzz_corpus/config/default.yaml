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
  max_scans: 0
features:
  delta_m: 0.1
  range_image:
    max_pixels: 16000000
  interest:
    enabled: true
    threshold: 0.15
    max_kernel_px: 8
    smooth_radius_factor: 0.0
  cover:
    radius_factor: 0.5
    min_support: 0
  descriptor:
    patch_size: 10
    vertical_threshold_deg: 10.0
    frame_fallback: "dominant"
    collinear_ratio: 0.05
    fill_passes: 2
    patch_sampling: "cell_max"
    splat_radius_cells: 1.5
    front_tolerance: 0.3
    coverage_fraction: 0.5
    weighted_normals: false
    patch_radius_factor: 1.0
    normal_radius_factor: 0.5
words:
  thin_to_epsilon: false
  smooth_radius_factor: 0.0
  max_points: 0
model:
  max_descriptor_distance: 0.0
reconstruction:
  epsilon_m: 0.0
likelihood:
  lambda: 1.0
  sigma_alpha: "coarser"
  window_sigmas: 3.0
  floor_shift_nats: 0.0
  criterion: "bic"
  bits_per_word_point: 16.0
  bits_per_instance: 40.0
  bits_per_point: 3.0
learning:
  candidates_per_round: 1
  max_candidates: 500
  patience: 0
  min_candidate_support: 0
refinement:
  iterations: 0
  max_distance_sigmas: 4.0
reduction:
  enabled: true
  hold_m_fixed: false
metrics:
  gzip_level: 6
simulator:
  noise_sigma_m: 0.01
  min_range_m: 0.1
  max_range_m: 50.0
  alpha_h_deg: 0.5
  alpha_v_deg: 0.5
  fov_h_deg: 0.0
  fov_v_deg: 0.0
codec:
  target_inliers: 0.95
  band_cells: 65536
  position_factor: 0.15
  rotation_factor: 0.15
  word_step_m: 0.0
  cross_scan: true
  words: "none"
  bytes_criterion: true
  coverage_sigmas: 0.9
  learn_sample_points: 300000
# How a run goes and how its pictures look: neither changes a number of the model, so a run
# resumed or reused with other values here is the same run.
run:
  scans_in_flight: 4
  checkpoint_every: 25
render:
  point_radius_px: 1.6
  point_radius_m: 0.0
  min_radius_px: 0.5
  max_radius_px: 6.0
  background: 250
  depth_fade: 0.35
  edge_shading: 1.0
