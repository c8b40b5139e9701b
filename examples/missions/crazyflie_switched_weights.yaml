# Switched stage weights (SPEC section 6, docs/decisions.md 41): the paper's 1 m forward flight,
# flown first with tracking-accurate weights (the design's state weights, input weights x 0.05:
# the controller spends input to hold the reference) and, from t = 8 s after a 2 s smooth ramp,
# with input-gentle weights (the design's input weights, state weights x 0.1). The design
# certifies the problem's weights L_i, R_i; every phase only scales them by factors in (0, 1],
# so every scheduled weight and every blend lies below the certified one and the LMI (9)
# decrease condition P_i - Phi'P_j Phi >= L_i + K'R_i K still bounds the scheduled stage cost.
name: crazyflie_switched_weights
problem: ../problems/crazyflie_forward.yaml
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
stage_weights:
  ramp: 2.0
  phases:
    - name: tracking-accurate
      input: {T: 0.05, omega: 0.05}
    - name: input-gentle
      from: 8.0
      state: {x: 0.1, z: 0.1, theta: 0.1, v_f: 0.1, v_u: 0.1, iz: 0.1}
