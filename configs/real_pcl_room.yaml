# PCL room scans (../shared/data/real/pcl_room_scans): drop the ~20 % self-hits within 0.5 m of
# the sensor (README); alpha 0.972 deg within a scan line (vertical), ~1.2 deg between lines.
# Each azimuth was scanned twice, so about 45k exact duplicates per scan are dropped on load.
input:
  format: "auto"
  min_range_m: 0.5
  alpha_h_deg: 1.2
  alpha_v_deg: 0.972
  drop_duplicates: true
