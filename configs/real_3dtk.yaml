# 3DTK example scans (../shared/data/real/3dtk_example_scans): the README's gates, 48 cm <= r <
# 3270 cm (no-returns at ~32.8 m, robot hits below ~20 cm), and alpha 0.5 deg in-plane, 0.517 deg
# between scan lines. Poses from the .pose files; set pose: "frames" for slam6d's registered ones.
input:
  format: "auto"
  min_range_m: 0.48
  max_range_m: 32.7
  alpha_h_deg: 0.5
  alpha_v_deg: 0.517
  pose: "pose"
