# The whole ring for a ground vehicle (examples/models/unicycle.yaml): 8 heading cells
# C_i = [i pi/4 - pi/8, i pi/4 + pi/8), i -> {i-1, i, i+1} (mod 8) from the turn-rate limit
# 1.5 rad/s at 10 Hz. Status (docs/results.md is not updated yet): the LMI (9) is certified on
# all 8 nodes; the tube sets are not (the heading nonlinearity over a pi/4 cell makes W about
# half of the per-sample control authority; Z_x half-width 0.78 m against state_error 0.6 m).
# Reference: docs/problem-format.md, docs/model-format.md.
name: unicycle_ring
model: {file: ../models/unicycle.yaml}
sample_time: 0.1
discretization: {method: euler, substeps: 1}
partition:
  coordinate: psi
  cells: 8
  offset: 0.0
  wrap: true
  edges: {rate_bound: 1.5}
bounds:
  state_error: {x: 0.6, y: 0.6, psi: 0.1}
  input_limits: {v: [-0.15, 0.15], w: [-0.15, 0.15], omega: [-1.5, 1.5]}
  disturbance: {x: 1.0e-3, y: 1.0e-3, psi: 1.0e-3}
weights:
  L: [10, 10, 1]
  R: [100, 100, 1]
mpc:
  horizon: 5
