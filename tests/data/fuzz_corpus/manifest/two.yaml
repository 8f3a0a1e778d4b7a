name: two
input: {min_range_m: 0.5, alpha_h_deg: 0.25, alpha_v_deg: 0.75}
scans:
  - file: sub/a.xyz
    pose: [0, -1, 0, 10,  1, 0, 0, 20,  0, 0, 1, 30,  0, 0, 0, 1]
  - file: sub/b.txt
    format: xyz
    unit_scale: 0.001
    alpha_h_deg: 2
