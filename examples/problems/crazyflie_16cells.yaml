# A custom partition: the CrazyFlie pitch ring in 16 cells of unequal width, fine around hover
# (0.05 rad next to theta = 0) and coarse further out:
#   cell:  0      1     2     3      4      5     6      7     8    9    10   11    12   13   14   15
#   from: -pi    -2.0  -1.0  -0.6  -0.35  -0.2  -0.1  -0.05   0   0.05 0.1  0.2  0.35 0.6  1.0  2.0
# The problem uses the eight cells 4..11, theta in [-0.35, 0.35). Found with `tubewalk design`
# (--no-sets, Euler, T_s = 0.04 s, SPEC's weights, |v| <= 0.1 m/s): cells 1..14 together are
# infeasible, diagnosed at cells 1 and 14 alone, which contain -+pi/2 (SPEC section 4); cells 2..13
# together certify (margin 0.0060, 18 s); cells 4..11 certify with margin 0.0042 in 5 s (480 LMI blocks).
# Hover, theta = 0, is the boundary of cells 7 and 8, so even the gentle forward flight switches
# nodes along its walk. Edges from the rate bound: one sample moves theta by at most 0.12 rad,
# which spans several narrow cells (40 edges).
name: crazyflie_16cells
model:
  name: crazyflie_longitudinal
  parameters: {mass: 0.034, gravity: 9.81, coriolis: false}
sample_time: 0.04
discretization: {method: euler, substeps: 1}
partition:
  coordinate: theta
  boundaries: [-3.141592653589793, -2.0, -1.0, -0.6, -0.35, -0.2, -0.1, -0.05, 0.0,
               0.05, 0.1, 0.2, 0.35, 0.6, 1.0, 2.0, 3.141592653589793]
  wrap: true
  use: [4, 5, 6, 7, 8, 9, 10, 11]
  edges: {rate_bound: 3.0}       # rad/s
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.1, v_f: 0.1, v_u: 0.1, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  disturbance: {x: 1.0e-3, z: 1.0e-3, theta: 1.0e-3, v_f: 1.0e-3, v_u: 1.0e-3, iz: 1.0e-3}
  jacobian_ranges: {v_f: [-0.1, 0.1], v_u: [-0.1, 0.1]}
weights:
  L: [10, 10, 1, 1, 1, 1]
  R: [898.8850370226833, 1]      # diag(100/(m g)^2, 1), as crazyflie_forward.yaml
mpc:
  horizon: 6
