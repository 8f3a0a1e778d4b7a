# The feature options that make recurrence work in the feature test
# (FeatureExtraction.RecurrentObjectMatchesAtCorrespondingPlace: 62 % of distinctive interest
# points on one copy of an object find their nearest descriptor at the same place on the other,
# against 37 % with the defaults): interest points chosen on a smoothed response, normals by
# weighted PCA over δ, the patch interpolated and reaching √2·δ. Off by default (paper mode);
# about half the feature-extraction speed. Combine with an experiment config, e.g.
#   recur3d learn --config configs/real_pcl_room.yaml --config configs/option_recurrent_features.yaml ...
features:
  interest:
    smooth_radius_factor: 0.25
  descriptor:
    normal_radius_factor: 1.0
    weighted_normals: true
    patch_sampling: "interpolated"
    patch_radius_factor: 1.4142135623730951
