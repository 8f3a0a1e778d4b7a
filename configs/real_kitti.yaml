# KITTI HDL-64E frames (../shared/data/real/kitti_hdl64_patchwork): alpha ~0.18 deg along
# azimuth; between rings 0.36 deg (upper 32 lasers) to 0.53 deg (lower 32), here 0.4 deg, the
# median the estimator measures on these files. No range gates needed (no NaN, no zero points).
input:
  format: "auto"
  alpha_h_deg: 0.18
  alpha_v_deg: 0.4
