# The torque-driven pendulum (examples/models/pendulum.yaml, phi = 0 hangs down) on five cells of a
# 16-cell ring, phi in [-5 pi/16, 5 pi/16) (cells 14, 15, 0, 1, 2, each pi/8 wide): the problem of the
# swing mission (examples/missions/pendulum_swing.yaml) between the equilibria phi = -0.7 and +0.7
# rad (held by tau = m g l sin(phi) = -/+6.32 N m). The Jacobian depends on phi through
# -g/l cos(phi). T_s = 0.02 s, Euler; D = 1e-3 per sample on phi and phi_dot (0.05 rad/s of rate
# error, 0.05 rad/s^2 of unmodelled acceleration). One input centre tau = 0 for every node with
# input_error 8 N m: the planner keeps u_ref in the intersection of every node's u_center +-
# input_error, and the nodes' own steady torques (m g l sin(Theta_i), up to 6.9 N m) would leave no
# common box for a swing from -0.7 to +0.7 rad (the reference needs -6.3 ... +6.3 N m and more).
name: pendulum_swing
model: {file: ../models/pendulum.yaml}
sample_time: 0.02
discretization: {method: euler, substeps: 1}
input_center: {tau: 0.0}
partition:
  coordinate: phi
  cells: 16
  offset: 0.0
  wrap: true
  use: [14, 15, 0, 1, 2]
  edges: {rate_bound: 3.0}
bounds:
  state_error: {phi: 0.15, phi_dot: 0.5}
  input_limits: {tau: [-12.0, 12.0]}
  input_error: {tau: 8.0}
  disturbance: {phi: 1.0e-3, phi_dot: 1.0e-3}
  jacobian_ranges: {phi_dot: [-2.0, 2.0]}
weights:
  L: [40, 1]
  R: [0.1]
sets:
  discretization_error: proved
mpc:
  horizon: 5
