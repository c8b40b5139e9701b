# A hopeless tube-set computation (issue 17): the 12-cell pitch ring on cells {11, 0, 1} with the
# tube problem's bounds. The LMI (9) certifies in seconds; the template RPI of the three nodes
# does not settle (it ran 17.6 minutes before it gave up at 200 iterations), so it is the
# problem the `--time-limit` test stops. It bounds the discretisation-error change by sampling
# (not proved): with the proved bound the minimal-RPI lower bound rejects the tube in 15 s
# before the time limit is reached, which is a different test.
name: ring12_tube
model:
  name: crazyflie_longitudinal
  parameters: {mass: 0.034, gravity: 9.81, coriolis: false}
sample_time: 0.04
discretization: {method: euler, substeps: 1}
partition:
  coordinate: theta
  cells: 12
  offset: 0.0
  wrap: true
  use: [11, 0, 1]
  edges: {rate_bound: 3.0}
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.05, v_f: 0.2, v_u: 0.2, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  input_error: {T: 0.05, omega: 0.6}
  disturbance: {x: 1.0e-4, z: 1.0e-4, theta: 1.0e-4, v_f: 1.0e-4, v_u: 1.0e-4, iz: 0}
  jacobian_ranges: {v_f: [-0.3, 0.3], v_u: [-0.3, 0.3]}
weights:
  L: [40, 40, 1, 10, 10, 20]
  R: [89.88850370226833, 0.1]
design:
  sample_check: 0
sets:
  template_powers: 3
  discretization_error: sampled
  # The RPI iteration does not settle on this ring (tau grows); since decisions 152-154 even 5000
  # iterations ended in 19 s (tau 1e8, "did not settle", before the test's 30 s limit), so the cap
  # is the largest the reader takes: the set computation outlasts any time limit the test sets.
  max_iterations: 1000000
mpc:
  horizon: 6
