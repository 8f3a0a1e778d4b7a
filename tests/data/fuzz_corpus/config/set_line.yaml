input.alpha_h_deg=0.5
learning: {max_candidates: 3}
