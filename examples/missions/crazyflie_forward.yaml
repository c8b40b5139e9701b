# The paper's mission: one metre forward at constant altitude, hover to hover (docs/mission-format.md).
# Altitude is relative to the cruise altitude (z = 0, docs/decisions.md 4). The forward problem
# certifies cells {7, 0, 1} with |v_f|, |v_u| <= 0.1 m/s in its Jacobian region (SPEC section 4);
# the reference keeps |v| <= 0.06 m/s so that the tracking error has room inside that range, and
# the final time is free in [10, 40] s.
name: crazyflie_forward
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
