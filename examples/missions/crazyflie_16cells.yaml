# The paper's 1 m forward flight, hover to hover, on the custom 16-cell partition
# (examples/problems/crazyflie_16cells.yaml, cells 4..11, theta in [-0.35, 0.35)). Hover sits on
# the boundary of cells 7 and 8, so the walk switches between them throughout the flight.
# |v| <= 0.06 m/s inside the problem's |v| <= 0.1 m/s Jacobian range (docs/decisions.md 26).
name: crazyflie_16cells
problem: ../problems/crazyflie_16cells.yaml
start: {x: 0.0, z: 0.0}
goal: {x: 1.0, z: 0.0}
goal_free: [iz]
floor: -0.5
duration: {min: 10.0, max: 40.0}
state_bounds:
  theta: [-0.3, 0.3]
  v_f: [-0.06, 0.06]
  v_u: [-0.06, 0.06]
weights:
  state: {z: 10.0, theta: 1.0, v_f: 1.0, v_u: 1.0}
  input: {T: 100.0, omega: 1.0}
  time: 0.01
planner: {type: none}
optimizer: {iterations: 300, seconds: 20, coarse_intervals: 20}
disturbance: {mode: uniform, scale: 1.0, seed: 1}
