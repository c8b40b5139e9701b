# The paper's mission: one metre forward at constant altitude, hover to hover (docs/mission-format.md).
# Altitude is relative to the cruise altitude (z = 0, docs/decisions.md 4). It flies on the tube
# problem (../problems/crazyflie_forward_tube.yaml): one node, the central pitch cell |theta| < 0.098
# rad of a 32-cell ring, whose tube sets certify (docs/results.md); the paper's 8-cell problem
# (crazyflie_forward.yaml) certifies the LMI but admits no tube inside its error bounds. The planner
# keeps |v| <= 0.06 m/s (inside jacobian_ranges - state_error = 0.1 m/s) and theta in the cell;
# the final time is free in [10, 40] s.
name: crazyflie_forward
problem: ../problems/crazyflie_forward_tube.yaml
start: {x: 0.0, z: 0.0}
goal: {x: 1.0, z: 0.0}
goal_free: [iz]
floor: -0.5
duration: {min: 10.0, max: 40.0}
state_bounds:
  theta: [-0.2, 0.2]
  v_f: [-0.06, 0.06]
  v_u: [-0.06, 0.06]
weights:
  state: {z: 10.0, theta: 1.0, v_f: 1.0, v_u: 1.0}
  input: {T: 100.0, omega: 1.0}
  time: 0.01
planner: {type: none}
optimizer: {iterations: 300, seconds: 20, coarse_intervals: 20}
disturbance: {mode: uniform, scale: 1.0, seed: 1}
