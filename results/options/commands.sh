#!/usr/bin/env bash
# The fit options of issue 4 (pose refinement, word smoothing) against the paper mode, on the
# simulated corridor and the real scans. Each row: `recur3d learn` with one data set's config
# plus the option, seed 1, then `recur3d evaluate --json` of the model written.
# Usage: results/options/commands.sh [BUILD_DIR]   (run from anywhere; writes next to itself)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
B=${1:-$root/build}/recur3d
R=$root/../shared/data/real
C=$root/configs
cd "$here"
[ -f corridor_person.h5 ] || "$B" simulate --preset corridor_person --out corridor_person.h5 --quiet
run() {  # name config input [--set ...]
    local name=$1 config=$2 input=$3
    shift 3
    [ -f "$name.json" ] && return 0
    "$B" learn --quiet --config "$config" --input "$input" --out "$name.h5" "$@"
    "$B" evaluate --model "$name.h5" --input "$input" --json >"$name.json.tmp"
    mv "$name.json.tmp" "$name.json"
}
options() {  # prefix config input
    run "$1_paper" "$2" "$3"
    run "$1_refine" "$2" "$3" --set refinement.iterations=5
    run "$1_smooth" "$2" "$3" --set words.smooth_radius_factor=0.25
    run "$1_refine_smooth" "$2" "$3" --set refinement.iterations=5 --set words.smooth_radius_factor=0.25
    run "$1_support20" "$2" "$3" --set learning.min_candidate_support=20
    run "$1_support20_refine" "$2" "$3" --set learning.min_candidate_support=20 --set refinement.iterations=5
}
options corridor_person "$C/paper_single_scene.yaml" corridor_person.h5
if [ -d "$R" ]; then
    options room_scan1 "$C/real_pcl_room.yaml" "$R/pcl_room_scans/room_scan1.pcd"
    options 3dtk_scan000 "$C/real_3dtk.yaml" "$R/3dtk_example_scans/scan000.3d"
else
    echo "commands.sh: $R is absent, real-scan rows skipped" >&2
fi
/usr/bin/python3 "$root/scripts/json_table.py" "$here"/*.json >"$here/table.md"
