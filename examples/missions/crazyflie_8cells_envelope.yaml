# A one-metre forward flight on the best certified design of the paper's 8-cell pitch ring
# (../problems/crazyflie_8cells_envelope.yaml: node 0 of the 8-cell ring, pitch -0.39..0.39 rad,
# D = 3e-4 per sample, every part of W proved; docs/results.md "Session 11: the best certified
# 8-cell design"). The reference stays in node 0: the problem's Jacobian ranges |v_f| <= 0.5,
# |v_u| <= 0.3 m/s minus the tube's bounds 0.24 and 0.29 leave it |v_f| <= 0.26 and |v_u| <= 0.01,
# and a visit of node 1 or 7 would need far more speed (v_f' = g sin(theta)). Settings as in
# crazyflie_forward_32cells.yaml, with the velocity bounds of this problem and a longer minimum
# duration (the reference cruises at 0.25 m/s).
name: crazyflie_8cells_envelope
problem: ../problems/crazyflie_8cells_envelope.yaml
start: {x: 0.0, z: 0.0}
goal: {x: 1.0, z: 0.0}
goal_free: [iz]
floor: -0.5
duration: {min: 4.0, max: 40.0}
state_bounds:
  theta: [-0.2, 0.2]
  v_f: [-0.25, 0.25]
  v_u: [-0.01, 0.01]
weights:
  state: {z: 10.0, theta: 0.0, v_f: 1.0, v_u: 1.0}
  input: {T: 100.0, omega: 0.001}
  time: 1000.0
planner: {type: none}
optimizer: {iterations: 300, seconds: 20, coarse_intervals: 20}
disturbance: {mode: uniform, scale: 1.0, seed: 1}
