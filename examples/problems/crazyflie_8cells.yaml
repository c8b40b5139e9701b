# The paper's ring (Kessler & Fagiano 2024): 8 pitch cells C_i = [Theta_i - pi/8, Theta_i + pi/8),
# Theta_i = i*pi/4, i -> {i-1, i, i+1} (mod 8) from the pitch-rate limit 3 rad/s at 25 Hz.
# Reference: docs/problem-format.md. Values: SPEC sections 4 and 9.
name: crazyflie_8cells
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
  edges: {rate_bound: 3.0}       # rad/s; one sample moves theta by at most 0.12 rad < pi/4
bounds:
  state_error: {x: 0.3, z: 0.2, theta: 0.1, v_f: 0.1, v_u: 0.1, iz: 0.2}
  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}
  disturbance: {x: 1.0e-3, z: 1.0e-3, theta: 1.0e-3, v_f: 1.0e-3, v_u: 1.0e-3, iz: 1.0e-3}
  jacobian_ranges: {v_f: [-0.1, 0.1], v_u: [-0.1, 0.1]}
weights:
  L: [10, 10, 1, 1, 1, 1]
  R: [898.8850370226833, 1]      # diag(100/(m g)^2, 1): SPEC's diag(100, 1) with thrust in units of m g
mpc:
  horizon: 6
