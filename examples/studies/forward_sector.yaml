# Base problem of the studies in this folder: the forward-flight sector θ ∈ [−3π/8, 3π/8) of the
# CrazyFlie (the paper's cells 7, 0, 1 when split in 3) as an interval partition, so that the
# studies can vary the number of cells. Everything else as examples/problems/crazyflie_forward.yaml.
name: forward_sector
model:
  name: crazyflie_longitudinal
  parameters: {mass: 0.034, gravity: 9.81, coriolis: false}
sample_time: 0.04
discretization: {method: euler, substeps: 1}
partition:
  coordinate: theta
  wrap: false
  cells: 3
  range: [-1.1780972450961724, 1.1780972450961724]
  edges: {rate_bound: 3.0}
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.1, v_f: 0.1, v_u: 0.1, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  disturbance: {x: 1.0e-3, z: 1.0e-3, theta: 1.0e-3, v_f: 1.0e-3, v_u: 1.0e-3, iz: 1.0e-3}
  jacobian_ranges: {v_f: [-0.1, 0.1], v_u: [-0.1, 0.1]}
weights:
  L: [10, 10, 1, 1, 1, 1]
  R: [898.8850370226833, 1]
design:
  sample_check: 0
sets:
  compute: false
