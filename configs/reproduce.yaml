# The experiments of `recur3d reproduce` (paper sec. IV), in order; see pipeline/reproduce.hpp
# for every key. Paths are relative to this file; real:REL is under real_data, and those
# experiments are skipped with a note when the folder is absent.
real_data: ../../shared/data/real

# --quick: the same experiments with reduced budgets (run time: see the README): fewer
# candidates everywhere, and the multi-scan sets cut to their first scans (per experiment below).
quick:
  set: ["learning.max_candidates=150"]

experiments:
  # IV-A scene compression: one simulated corridor scan with a person, 500 candidates.
  - name: corridor_person
    section: "IV-A scene compression"
    input: preset:corridor_person
    config: paper_single_scene.yaml
    paper: single_scene

  # IV-B scene rebuilding: the second scene of the same building, encoded with that alphabet.
  - name: corridor_person_2
    section: "IV-B scene rebuilding"
    input: preset:corridor_person_2
    alphabet_from: corridor_person
    paper: rebuild

  # IV-C larger data sets.
  - name: corridor_31
    section: "IV-C corridor, 31 scans"
    input: preset:corridor_31
    config: paper_corridor.yaml
    paper: corridor
    quick: {max_scans: 3}
  - name: campus_360
    section: "IV-C 360 deg outdoor"
    input: preset:campus_360
    config: paper_outdoor.yaml
    paper: outdoor
    quick: {max_scans: 1}

  # Real scans (../shared/data/real).
  - name: room_scan1
    section: "real: PCL room scan 1"
    input: real:pcl_room_scans/room_scan1.pcd
    config: real_pcl_room.yaml
  - name: room_scan2
    section: "real: PCL room scan 2 rebuilt"
    input: real:pcl_room_scans/room_scan2.pcd
    config: real_pcl_room.yaml
    alphabet_from: room_scan1
  - name: 3dtk
    section: "real: 3DTK, 3 scans"
    input: real:3dtk_example_scans
    config: real_3dtk.yaml
    quick: {max_scans: 1}
  # The KITTI frames have no poses, so one frame learns and the next is rebuilt with its words.
  - name: kitti_000000
    section: "real: KITTI HDL-64E frame"
    input: real:kitti_hdl64_patchwork/000000.bin
    config: real_kitti.yaml
    set: ["features.delta_m=0.25"]
  - name: kitti_000001
    section: "real: KITTI next frame rebuilt"
    input: real:kitti_hdl64_patchwork/000001.bin
    config: real_kitti.yaml
    alphabet_from: kitti_000000
