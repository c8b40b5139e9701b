# A problem whose full design (LMI (9) and tube sets) takes about 0.1 s: the pendulum on one cell of
# a 16-cell ring. Its tube certifies for D = 1e-3 and 4e-3 per sample, not for 8e-3 (the tightened
# phi constraint is empty). Base problem of envelope_tiny.yaml (ctest example.study_envelope_tiny).
name: envelope_tiny
model: {file: ../../../examples/models/pendulum.yaml}
sample_time: 0.02
discretization: {method: euler, substeps: 1}
partition:
  coordinate: phi
  cells: 16
  offset: 0.0
  wrap: true
  use: [0]
  edges: {rate_bound: 1.0}
bounds:
  state_error: {phi: 0.3, phi_dot: 1.0}
  input_limits: {tau: [-10.0, 10.0]}
  input_error: {tau: 4.0}
  disturbance: {phi: 1.0e-3, phi_dot: 1.0e-3}
weights:
  L: [10, 1]
  R: [0.1]
design:
  sample_check: 0
mpc:
  horizon: 5
