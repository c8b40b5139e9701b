# The paper's one-metre forward flight at flight speed on a three-node graph with certified tube
# sets (../problems/crazyflie_forward_3nodes.yaml: nodes {63, 0, 1} of a 64-cell pitch ring, common
# tube Z_x, terminal sets alpha_i Z_x, every part of W proved; docs/results.md). The reference
# accelerates to |v_f| = 0.5 m/s (the reference region: jacobian_ranges 0.7 - state_error 0.2) in
# 10 samples of node 1 (pitch 0.049..0.147 rad), cruises in node 0 and brakes in 10 samples of
# node 63: walk 0 -> 1 -> 0 -> 63 -> 0, one metre in 2.6 s. Free final time in [2.5, 40] s with
# time weight 1000, no pitch weight and pitch-rate weight 0.001. Everything else as in
# crazyflie_forward.yaml.
name: crazyflie_forward_3nodes
problem: ../problems/crazyflie_forward_3nodes.yaml
start: {x: 0.0, z: 0.0}
goal: {x: 1.0, z: 0.0}
goal_free: [iz]
floor: -0.5
duration: {min: 2.5, max: 40.0}
state_bounds:
  theta: [-0.2, 0.2]
  v_f: [-0.5, 0.5]
  v_u: [-0.06, 0.06]
weights:
  state: {z: 10.0, theta: 0.0, v_f: 1.0, v_u: 1.0}
  input: {T: 100.0, omega: 0.001}
  time: 1000.0
planner: {type: none}
optimizer: {iterations: 300, seconds: 20, coarse_intervals: 20}
disturbance: {mode: uniform, scale: 1.0, seed: 1}
