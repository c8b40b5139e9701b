# The whole ring for a ground vehicle (examples/models/unicycle.yaml, a slip unicycle x, y, psi with
# forward speed v, lateral speed w and turn rate omega): 8 heading cells
# C_i = [i pi/4 - pi/8, i pi/4 + pi/8), i -> {i-1, i, i+1} (mod 8) from the turn-rate limit
# 1 rad/s at 10 Hz. Every node is certified with tube sets and every part of W is proved
# (`tubewalk design` prints certified: true; docs/results.md, "The whole ring: a slip unicycle";
# docs/decisions.md 120). What makes the tube fit (the first version of this file did not):
#  - input_error (the box the applied input keeps around the reference): v, w +-0.15 m/s and
#    omega +-0.3 rad/s instead of the half input range (omega +-1.5 rad/s). The proved change of the
#    Euler-vs-RK4 discretisation error is first order in it (T_s^2/2 (|nu| d_omega + |omega| d_nu));
#    with +-1.5 rad/s it was 0.0215 m wide per sample, now 0.0049;
#  - heading error bound 0.02 rad (the heading tube needs 0.0012): the mismatch W_mm of the
#    prediction is first order in it (the rotation R(psi) of the speeds changes over the error);
#  - fast gains: L/R = 50 (per-sample contraction about 0.5; the old L/R = 0.1 gave a minimal RPI
#    set of 0.75 of the error bounds, now 0.06);
#  - the reference input lies in u_center +- input_error (docs/problem-format.md): |v_ref|,
#    |w_ref| <= 0.15 m/s, |omega_ref| <= 0.3 rad/s. The speed bound 0.3 m/s is the vehicle's.
# D: 1 mm per sample on x, y (1 cm/s of wheel slip or speed error) and 1 mrad per sample on psi
# (0.01 rad/s of turn-rate error), uniform in the box.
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
  edges: {rate_bound: 1.0}
bounds:
  state_error: {x: 0.2, y: 0.2, psi: 0.02}
  input_limits: {v: [-0.3, 0.3], w: [-0.3, 0.3], omega: [-1.0, 1.0]}
  input_error: {v: 0.15, w: 0.15, omega: 0.3}
  disturbance: {x: 1.0e-3, y: 1.0e-3, psi: 1.0e-3}
weights:
  L: [100, 100, 10]
  R: [2, 2, 0.2]
sets:
  template_powers: 3
  discretization_error: proved
mpc:
  horizon: 5
