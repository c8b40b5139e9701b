# The flight target on the coarsest pitch ring that certifies it (issue 13, item 5; docs/results.md,
# "D = 1e-3 certified"): the one-metre forward flight with D = 1e-3 per sample on x, z, theta, v_f,
# v_u, peak speed 0.5 m/s and at least five consecutive samples in each side node, on the nodes
# {31, 0, 1} of a 32-cell pitch ring (cells of 0.196 rad = 11.25 deg: |theta| < 0.295 rad).
#  - the graph is a path: one sample moves theta by at most 0.12 rad < one cell, so 31 -> {31, 0},
#    0 -> {31, 0, 1}, 1 -> {0, 1}; the tube Z_x is common to the three nodes;
#  - as crazyflie_forward_3nodes.yaml (64 cells; plant correction, every part of W proved, W's
#    linearisation part by its second-order remainder, decision 140; v_f Jacobian range +-0.7 so
#    the reference may fly |v_f| <= 0.5; v_u error 0.25) except:
#  - input_error omega 0.8 rad/s (0.6 on 64 cells): the tightening keeps u_ref + ubar - K e within
#    the applied-input box, and on 32 cells K Z_x needs 0.69 rad/s of omega (with 0.7 it needs
#    0.705; 0.8 leaves room);
#  - six template powers (four on 64 cells): with four the theta half-width of Z_x is 0.0511
#    against the bound 0.05, with six it fits;
#  - envelope_ring_flight.yaml shows 48 cells certify with the 64-cell settings and 24 cells fail
#    (theta tube 0.065 > 0.05 even with these settings).
#  - sets.terminal: scaled_tube (decision 165): X_f(i) = alpha_i Z_x directly; the maximal
#    admissible sets' growth empties out here as on 64 cells, and its fallback is this same family.
name: crazyflie_forward_32cells
model:
  name: crazyflie_longitudinal
  parameters: {mass: 0.034, gravity: 9.81, coriolis: false}
sample_time: 0.04
discretization: {method: euler, substeps: 1}
partition:
  coordinate: theta
  cells: 32
  offset: 0.0
  wrap: true
  use: [31, 0, 1]
  edges: {rate_bound: 3.0}
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.05, v_f: 0.2, v_u: 0.25, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  input_error: {T: 0.05, omega: 0.8}
  disturbance: {x: 1.0e-3, z: 1.0e-3, theta: 1.0e-3, v_f: 1.0e-3, v_u: 1.0e-3, iz: 0}
  jacobian_ranges: {v_f: [-0.7, 0.7], v_u: [-0.32, 0.32]}
weights:
  L: [40, 40, 1, 10, 10, 20]
  R: [89.88850370226833, 0.1]
design:
  plant_correction: true
sets:
  template_powers: 6
  terminal: scaled_tube
  discretization_error: proved
mpc:
  horizon: 6
