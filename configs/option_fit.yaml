# The fit and compression options measured in results/options/: instance poses fitted by ICP
# after learning (outliers at 2σ on corridor_person 19.2 % -> 10.3 %) and candidate words only
# from features with at least 20 points within δ (room_scan1 compression 66.7 % -> 53.9 %, with
# refinement). Off by default (paper mode). Layer it on an experiment config:
#   recur3d learn --config configs/real_pcl_room.yaml --config configs/option_fit.yaml ...
learning:
  min_candidate_support: 20
refinement:
  iterations: 5
