# The best certified design on the paper's 8-cell pitch ring (issue 13, "certified envelope";
# docs/results.md "Session 11: the best certified 8-cell design"): the paper's partition (8 cells
# of 0.785 rad, T_s = 0.04 s, plant correction, second-order W, every part of W proved) reduced to
# its hover cell, node 0 (pitch -0.39..0.39 rad). It is crazyflie_8cells_tube.yaml with:
#  - partition.use: [0] (was [7, 0, 1]). Nodes 1 and 7 (pitch 0.39..1.18 rad and its mirror) carry
#    no tube with any gains tried, even alone, at D = 1e-5 and |v| <= 0.05 m/s: their template RPI
#    iteration diverges, or settles with a theta tube 4-14 times the 0.05 bound (the velocity-to-
#    position map rotates by 51 degrees across the cell). They are also out of reach of a reference at these
#    speeds: v_f' = g sin(theta), so entering node 1 with |omega_ref| <= 0.6 rad/s changes v_f by
#    more than 2.4 m/s (see the results section);
#  - D = 3e-4 per sample on x, z, theta, v_f, v_u (the target 1e-3 fails at node 0 alone: the
#    z, theta, v and iz tubes exceed their bounds by 11-45 %);
#  - Jacobian ranges |v_f| <= 0.5, |v_u| <= 0.3 m/s (the reference flies |v_f| <= 0.26, |v_u| <= 0.01);
#  - a faster pitch loop: L on theta 100 (was 1); with 1 the theta tube is 0.0563 > 0.05 here;
#  - state_error v_f 0.24, v_u 0.29, iz 0.25 (were 0.2, 0.2, 0.2): the tube's half-widths are 0.222,
#    0.288 and 0.237; x, z and theta keep the target's 0.3, 0.2 and 0.05;
#  - sets.template_powers: 6 (was 3): with 3 the tube is 5-9 % wider (theta 0.0511 > 0.05,
#    v_u 0.306 > 0.29).
# `tubewalk design` takes about 4 s; the flight is ../missions/crazyflie_8cells_envelope.yaml.
name: crazyflie_8cells_envelope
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
  use: [0]
  edges: {rate_bound: 3.0}       # rad/s; among the used cells: 0 -> {0}
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.05, v_f: 0.24, v_u: 0.29, iz: 0.25}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  input_error: {T: 0.05, omega: 0.6}
  disturbance: {x: 3.0e-4, z: 3.0e-4, theta: 3.0e-4, v_f: 3.0e-4, v_u: 3.0e-4, iz: 0}
  jacobian_ranges: {v_f: [-0.5, 0.5], v_u: [-0.3, 0.3]}
weights:
  L: [40, 40, 100, 10, 10, 20]
  R: [89.88850370226833, 0.1]
design:
  plant_correction: true
  sample_check: 0
sets:
  template_powers: 6
  terminal: scaled_tube            # its maximal admissible sets fail (as on the forward problems, decision 165): alpha_i Z_x directly
  discretization_error: proved
mpc:
  horizon: 6
