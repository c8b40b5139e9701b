# The goal is behind a wall that spans the whole sampling box: the planner spends its iteration
# budget and `tubewalk plan` exits 3 (no path, or the refinement of the approximate path fails).
problem: ../../../examples/problems/crazyflie_forward.yaml
goal: {x: 1.0, z: 0.0}
goal_free: [iz]
floor: -0.4
obstacles:
  - {name: wall, box: {center: [0.5, 0.0], half_size: [0.03, 2.0]}}
duration: {min: 10.0, max: 40.0}
state_bounds: {theta: [-0.2, 0.2], v_f: [-0.06, 0.06], v_u: [-0.06, 0.06]}
planner:
  type: sst
  iterations: 2000
  seconds: 10
  input_bounds: {T: [0.3235, 0.3435], omega: [-0.1, 0.1]}
optimizer: {iterations: 50, seconds: 5}
