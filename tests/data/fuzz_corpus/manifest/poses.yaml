name: kitti
scans:
  - {file: 000000.bin, format: kitti}
  - file: scan001.3d
    pose_file: scan001.pose
    max_range_m: 80
