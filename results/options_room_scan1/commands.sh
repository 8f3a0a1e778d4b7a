B=/work/main/build-lead/recur3d; R=/work/shared/data/real; C=/work/main/configs
IN=$R/pcl_room_scans/room_scan1.pcd
run() { name=$1; shift; $B learn --quiet --config $C/real_pcl_room.yaml --input $IN --out $name.h5 "$@" && $B evaluate --model $name.h5 --input $IN --json > $name.json 2>/dev/null; }
run paper
run min_support_20 --set features.cover.min_support=20
run mdl --set likelihood.criterion=mdl
run hold_m_fixed --set reduction.hold_m_fixed=true
run delta_020 --set features.delta_m=0.20
