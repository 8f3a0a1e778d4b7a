B=/work/main/build-lead/recur3d; R=/work/shared/data/real; C=/work/main/configs
IN=$R/pcl_room_scans/room_scan1.pcd
run() { name=$1; shift; $B learn --quiet --config $C/real_pcl_room.yaml --input $IN --out $name.h5 "$@" && $B evaluate --model $name.h5 --input $IN --json > $name.json 2>/dev/null; }
run paper
run min_support_20 --set features.cover.min_support=20
run mdl --set likelihood.criterion=mdl
run hold_m_fixed --set reduction.hold_m_fixed=true
run delta_020 --set features.delta_m=0.20
# 2026-12-16: the feature options of configs/option_recurrent_features.yaml (merged into one
# config with real_pcl_room.yaml, since --config takes one file)
cat $C/real_pcl_room.yaml $C/option_recurrent_features.yaml | grep -v '^#' > /tmp/room_recurrent.yaml
$B learn --quiet --config /tmp/room_recurrent.yaml --input $IN --out recurrent_features.h5 && $B evaluate --model recurrent_features.h5 --input $IN --json > recurrent_features.json
