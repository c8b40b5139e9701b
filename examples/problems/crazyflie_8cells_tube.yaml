# The paper's graph with tube sets (issue 13): the forward cells {7, 0, 1} of the 8-cell pitch ring
# (Kessler & Fagiano 2024; crazyflie_forward.yaml is the same graph without the tube problem's
# bounds) with the bounds of the certified tube problem (crazyflie_forward_tube.yaml) and the
# issue's flight targets: D = 1e-3 per sample on x, z, theta, v_f, v_u and Jacobian ranges
# |v_f|, |v_u| <= 0.5 m/s. It is the base problem of the envelope study
# examples/studies/envelope_8cells.yaml, which scales D and the speed range and says what
# certifies and why the rest fails (docs/results.md, "Certified envelope").
#  - edges from the rate bound among the used cells: 7 -> {7, 0}, 0 -> {7, 0, 1}, 1 -> {0, 1};
#  - |dtheta| <= 0.05 rad, |dv| <= 0.2 m/s, the applied input within T +- 0.05 N and
#    omega +- 0.6 rad/s of the reference (input_error: bounds the change of the Euler-vs-RK4
#    discretisation error entering the tube), D = 0 on the computed integrator iz;
#  - faster closed loop than the paper's weights: L = diag(40, 40, 1, 10, 10, 20), R = diag(89.9, 0.1);
#  - sets.discretization_error: proved (the default, written out): unlike crazyflie_forward_tube.yaml,
#    which keeps the SAMPLED bound of the Euler-vs-RK4 change (its proved bound does not fit that
#    tube, decision 55) and therefore never certifies end to end, every part of W here is a proved
#    bound, so "certified" in the envelope means certified by proof;
#  - design.plant_correction: true (decision 106) and the default sets.w_bound: auto, which picks the
#    second-order linearisation remainder (decision 140): the tightest sound W the chain has.
name: crazyflie_8cells_tube
model:
  name: crazyflie_longitudinal
  parameters: {mass: 0.034, gravity: 9.81, coriolis: false}
sample_time: 0.04
discretization: {method: euler, substeps: 1}
partition:
  coordinate: theta
  cells: 8
  offset: 0.0
  wrap: true
  use: [7, 0, 1]
  edges: {rate_bound: 3.0}       # rad/s; one sample moves theta by at most 0.12 rad < pi/4
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.05, v_f: 0.2, v_u: 0.2, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  input_error: {T: 0.05, omega: 0.6}
  disturbance: {x: 1.0e-3, z: 1.0e-3, theta: 1.0e-3, v_f: 1.0e-3, v_u: 1.0e-3, iz: 0}
  jacobian_ranges: {v_f: [-0.5, 0.5], v_u: [-0.5, 0.5]}
weights:
  L: [40, 40, 1, 10, 10, 20]
  R: [89.88850370226833, 0.1]
design:
  plant_correction: true
  sample_check: 0
sets:
  template_powers: 3
  discretization_error: proved
mpc:
  horizon: 6
