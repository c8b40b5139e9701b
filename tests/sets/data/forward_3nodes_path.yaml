# The three-node forward problem (examples/problems/crazyflie_forward_3nodes.yaml) with the rate
# bound lowered to 2 rad/s: one sample moves theta by 0.08 rad < the cell width 0.098 rad, so the
# graph is the path 63 <-> 0 <-> 1 (self-loops, no 63 <-> 1 edge); per-node tubes (decision 131).
name: crazyflie_forward_3nodes_path
model:
  name: crazyflie_longitudinal
  parameters: {mass: 0.034, gravity: 9.81, coriolis: false}
sample_time: 0.04
discretization: {method: euler, substeps: 1}
partition:
  coordinate: theta
  cells: 64
  offset: 0.0
  wrap: true
  use: [63, 0, 1]
  edges: {rate_bound: 2.0}
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.05, v_f: 0.2, v_u: 0.25, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  input_error: {T: 0.05, omega: 0.6}
  disturbance: {x: 1.0e-4, z: 1.0e-4, theta: 1.0e-4, v_f: 1.0e-4, v_u: 1.0e-4, iz: 0}
  jacobian_ranges: {v_f: [-0.7, 0.7], v_u: [-0.32, 0.32]}
weights:
  L: [40, 40, 1, 10, 10, 20]
  R: [89.88850370226833, 0.1]
design:
  plant_correction: true
sets:
  template_powers: 4
  discretization_error: proved
  tube: per_node
mpc:
  horizon: 6
