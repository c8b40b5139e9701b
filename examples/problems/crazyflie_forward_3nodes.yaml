# A certified multi-node tube problem with every part of W proved (docs/results.md, "A three-node
# graph with certified tube sets"): the tube problem of the paper's mission
# (crazyflie_forward_tube.yaml) on a finer ring, so that the forward flight walks over three nodes
# instead of staying in one.
#  - 64 pitch cells of 0.098 rad (5.6 deg) and the nodes {63, 0, 1}: |theta| < 0.147 rad. The
#    rate bound makes the graph complete (one sample moves theta by up to 0.12 rad > one cell),
#    so every node may follow every node and the tube Z_x is common to the three nodes;
#  - plant-consistent polytopes (design.plant_correction, decision 106) and the proved bound of
#    the discretisation-error change (sets.discretization_error: proved): no part of W is sampled;
#  - v_f Jacobian range +-0.7 m/s: with the error bound 0.2 the reference may fly |v_f| <= 0.5 m/s
#    (the issue's flight speed; the mission reaches a peak of 0.50 m/s);
#  - |v_u| error 0.25 and v_u Jacobian range +-0.32 (as the one-node tube problem's 0.25), and
#    four template powers (template_powers: 4): with three the tube's theta half-width is 0.05001
#    against the bound 0.05 (session 6); with four it fits (Z_x theta 0.0459);
#  - the maximal admissible terminal sets of the three nodes' loops empty out in their second
#    round or reach their row cap, so X_f(i) is the certified tube scaled to fit the constraints, invariant
#    for every vertex loop of every node (decisions 48, 108);
#    sets.terminal: scaled_tube takes that X_f(i) = alpha_i Z_x without the failing attempt
#    (decision 165: the same sets and proofs, 2.7 s less);
#  - D = 1e-3 per sample on x, z, theta, v_f, v_u (the issue's disturbance): it fits since W bounds
#    the linearisation error by its second-order remainder (sets.w_bound: second_order, the default; decision 140);
#    with the mean-value pair (sets.w_bound: mean_value) the tube's theta half-width is 0.060 > 0.05;
#  - everything else as in crazyflie_forward_tube.yaml (bounds, input_error, weights).
name: crazyflie_forward_3nodes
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
  edges: {rate_bound: 3.0}
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.05, v_f: 0.2, v_u: 0.25, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  input_error: {T: 0.05, omega: 0.6}
  disturbance: {x: 1.0e-3, z: 1.0e-3, theta: 1.0e-3, v_f: 1.0e-3, v_u: 1.0e-3, iz: 0}
  jacobian_ranges: {v_f: [-0.7, 0.7], v_u: [-0.32, 0.32]}
weights:
  L: [40, 40, 1, 10, 10, 20]
  R: [89.88850370226833, 0.1]
design:
  plant_correction: true
sets:
  template_powers: 4
  terminal: scaled_tube
  discretization_error: proved
mpc:
  horizon: 6
