# How many pitch cells does the forward sector need, and how large a velocity range can the
# Jacobian region cover, as the pitch-error bound grows? For every (cells, pitch error) the
# bisection finds the largest s ≤ 50 for which |v_f|, |v_u| ≤ 0.1·s m/s is certified (a run with
# upper 10 certified every point at 1 m/s; see docs/decisions.md, entry 28).
#   tubewalk study examples/studies/cells_vs_pitch_error.yaml --out study-out
title: forward sector - cells vs pitch-error bound (largest certified velocity scale)
problem: forward_sector.yaml
grid:
  - {parameter: partition.cells, values: [1, 2, 3, 4]}
  - {parameter: bounds.state_error.theta, values: [0.05, 0.1, 0.2]}
bisection:
  parameters: [bounds.jacobian_ranges.v_f, bounds.jacobian_ranges.v_u]
  lower: 0.0
  upper: 50.0
  tolerance: 2.5
sample_check: 0
