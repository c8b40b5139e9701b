# Forward flight with certified tube sets (docs/results.md, "Tube sets of the forward flight").
# The paper's 8-cell problem (crazyflie_forward.yaml) certifies the LMI but admits no RPI tube
# inside its error bounds; this problem changes what the tube needs:
#  - 32 pitch cells (11.25 deg) and one node, the central cell |theta| < 0.098 rad (5.6 deg), which
#    the one-metre flight never leaves: its Jacobian polytope spans 0.3 rad of pitch instead of
#    0.99 rad. With nodes {31, 0, 1} the LMI certifies but the common tube does not fit
#    (|dtheta| tube 0.066 > 0.05; docs/results.md);
#  - |dtheta| <= 0.05 rad: the local model mismatch (J_mean - J_ref) xbar is second order in it;
#  - |dv| <= 0.2 m/s, Jacobian ranges |v| <= 0.3 m/s (the reference keeps |v| <= 0.1 m/s);
#  - input_error: the applied input stays within T +- 0.05 N, omega +- 0.6 rad/s of the reference
#    (the QP's nominal input is tightened by K Z_x inside that box), which bounds the change of
#    the Euler-vs-RK4 discretisation error entering the tube;
#  - D = 1e-4 per sample on the physical states and 0 on the integrator iz (computed, exact);
#  - plant-consistent polytope (design.plant_correction, decision 106): the Euler Jacobians plus a
#    fitted correction toward the RK4 plant, in every vertex and in the QP's prediction; W keeps
#    only the proved remainder of the fit, so every part of W is proved (no sampled term);
#  - |dv_u| <= 0.25 m/s with the Jacobian range |v_u| <= 0.32 m/s (the tube needs 0.22 in v_u);
#  - faster closed loop: L = diag(40, 40, 1, 10, 10, 20), R = diag(89.9, 0.1) (thrust in N).
#  - sets.terminal: scaled_tube (decision 165): X_f(0) = alpha Z_x directly; the maximal admissible
#    set's growth reaches its row cap here, and its fallback is this same set (the same X_f and
#    proofs, 0.8 s less).
name: crazyflie_forward_tube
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
  use: [0]
  edges: {rate_bound: 3.0}
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.05, v_f: 0.2, v_u: 0.25, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  input_error: {T: 0.05, omega: 0.6}
  disturbance: {x: 1.0e-4, z: 1.0e-4, theta: 1.0e-4, v_f: 1.0e-4, v_u: 1.0e-4, iz: 0}
  jacobian_ranges: {v_f: [-0.3, 0.3], v_u: [-0.32, 0.32]}
weights:
  L: [40, 40, 1, 10, 10, 20]
  R: [89.88850370226833, 0.1]
design:
  plant_correction: true
sets:
  template_powers: 3
  terminal: scaled_tube
  discretization_error: proved
mpc:
  horizon: 6
