# The paper's one-metre forward flight with the issue's targets on the coarsest pitch ring that
# certifies them (../problems/crazyflie_forward_32cells.yaml: nodes {31, 0, 1} of a 32-cell ring,
# D = 1e-3 per sample, every part of W proved; docs/results.md "D = 1e-3 certified"): the reference
# accelerates to |v_f| = 0.5 m/s in node 1 (pitch 0.098..0.295 rad), cruises in node 0 and brakes
# in node 31: walk 0 -> 1 -> 0 -> 31 -> 0 with 6 consecutive samples in each side node, one metre
# in 2.6 s. The mission settings are those of crazyflie_forward_3nodes.yaml (64 cells).
# This is the main job's mission (scripts/main-job.sh).
name: crazyflie_forward_32cells
problem: ../problems/crazyflie_forward_32cells.yaml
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
