# The paper's one-metre forward flight on a three-node graph with certified tube sets
# (../problems/crazyflie_forward_3nodes.yaml: nodes {63, 0, 1} of a 64-cell pitch ring, common
# tube Z_x, terminal sets alpha_i Z_x; docs/results.md). The reference pitch (up to 0.098 rad) walks
# 0 -> 1 -> 0 -> 63 -> 0: the planner keeps theta in the certified cells (|theta| < 0.147 rad);
# against crazyflie_forward.yaml the flight is faster and pitches harder, so that it leaves the
# central cell (|theta| < 0.049 rad): |v_f| <= 0.09 m/s (inside jacobian_ranges - state_error =
# 0.1 m/s), final time free in [5, 40] s with time weight 1000, no pitch weight and pitch-rate
# weight 0.001. Everything else as in crazyflie_forward.yaml.
name: crazyflie_forward_3nodes
problem: ../problems/crazyflie_forward_3nodes.yaml
start: {x: 0.0, z: 0.0}
goal: {x: 1.0, z: 0.0}
goal_free: [iz]
floor: -0.5
duration: {min: 5.0, max: 40.0}
state_bounds:
  theta: [-0.2, 0.2]
  v_f: [-0.09, 0.09]
  v_u: [-0.06, 0.06]
weights:
  state: {z: 10.0, theta: 0.0, v_f: 1.0, v_u: 1.0}
  input: {T: 100.0, omega: 0.001}
  time: 1000.0
planner: {type: none}
optimizer: {iterations: 300, seconds: 20, coarse_intervals: 20}
disturbance: {mode: uniform, scale: 1.0, seed: 1}
