# Coarsest ring for the flight target (issue 13, item 5): the certified three-node flight problem
# (examples/problems/crazyflie_forward_3nodes.yaml: D = 1e-3 per sample, v_f Jacobian range
# +-0.7 m/s so that the reference may fly |v_f| <= 0.5 m/s, plant correction, every part of W
# proved) on pitch rings of n cells with the forward cells {n - 1, 0, 1} as nodes; coarse to fine,
# the study stops at the first count whose full design (LMI (9) and tube sets) certifies.
# Run:
#   build/bin/tubewalk study examples/studies/envelope_ring_flight.yaml --out out/envelope_ring_flight
type: envelope
title: coarsest pitch ring for the flight target - nodes {n-1, 0, 1}, D = 1e-3, |v_f| <= 0.5 m/s
problem: ../problems/crazyflie_forward_3nodes.yaml
cells: {values: [8, 12, 16, 24, 32, 48, 64], use: [-1, 0, 1]}
time_limit: 300
