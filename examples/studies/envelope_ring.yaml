# Coarsest ring (issue 13, item 4): the tube problem of the paper's graph
# (examples/problems/crazyflie_8cells_tube.yaml: D = 1e-3, |v| <= 0.5 m/s) on pitch rings of n cells
# with the three forward cells {n - 1, 0, 1} as nodes; the counts run coarse to fine and the study
# stops at the first whose full design (LMI (9) and tube sets) certifies.
# Run:
#   build/bin/tubewalk study examples/studies/envelope_ring.yaml --out out/envelope_ring
type: envelope
title: coarsest pitch ring with nodes {n-1, 0, 1} - D = 1e-3, |v| <= 0.5 m/s
problem: ../problems/crazyflie_8cells_tube.yaml
cells: {values: [8, 12, 16, 24, 32, 48, 64], use: [-1, 0, 1]}
time_limit: 300
