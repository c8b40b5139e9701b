# Certified envelope of the paper's graph (issue 13, item 4): nodes {7, 0, 1} of the 8-cell pitch
# ring with tube sets (examples/problems/crazyflie_8cells_tube.yaml: D = 1e-3, |v| <= 0.5 m/s).
# Every value is a full design (Jacobian polytopes, LMI (9), tube sets, certification report):
#  - disturbance: the largest scale s of every bounds.disturbance entry (D = s * 1e-3) that certifies;
#  - speed: the largest scale s of bounds.jacobian_ranges v_f, v_u (|v| <= s * 0.5 m/s) that certifies;
#  - grid: LMI (9) gains against the tube-aware gains (design.tube_aware, decision 56).
# Add a grid axis to compare more variants, e.g. {parameter: sets.template_powers, values: [0, 3]}.
# Run (docs/results.md, "Certified envelope"):
#   build/bin/tubewalk study examples/studies/envelope_8cells.yaml --out out/envelope_8cells
type: envelope
title: paper's graph {7, 0, 1} with tube sets - certified envelope
problem: ../problems/crazyflie_8cells_tube.yaml
disturbance: {lower: 0.01, upper: 10, tolerance: 0.25, log: true}
speed: {lower: 0.1, upper: 4, tolerance: 0.25, log: true}
grid:
  - {parameter: design.tube_aware, values: [false, true]}
time_limit: 300        # seconds per design; a design stopped by it counts as not certified
