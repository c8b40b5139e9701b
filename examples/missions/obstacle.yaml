# Around two obstacles in the x-z plane: a pillar (circle) and a block (box) on the straight
# line between start and goal. OMPL (SST) finds a way around both on the certified cells
# {7, 0, 1}; Ipopt refines it at T_s with a 2 cm clearance at every sample.
name: obstacle
problem: ../problems/crazyflie_forward.yaml
start: {x: 0.0, z: 0.0}
goal: {x: 1.2, z: 0.0}
goal_free: [iz]
floor: -0.4
obstacles:
  - {name: pillar, circle: {center: [0.4, 0.0], radius: 0.1}}
  - {name: block, box: {center: [0.8, 0.0], half_size: [0.05, 0.1]}}
obstacle_margin: 0.02
duration: {min: 12.0, max: 60.0}
state_bounds:
  x: [-0.2, 1.4]
  z: [-0.4, 0.4]
  theta: [-0.2, 0.2]
  v_f: [-0.06, 0.06]
  v_u: [-0.06, 0.06]
weights:
  state: {theta: 1.0, v_f: 1.0, v_u: 1.0}
  input: {T: 100.0, omega: 1.0}
  time: 0.01
planner:
  type: sst
  iterations: 100000
  seconds: 20
  seed: 1
  steps: [5, 25]
  input_bounds: {T: [0.3235, 0.3435], omega: [-0.1, 0.1]}
  goal_tolerance: {x: 0.08, z: 0.08}
optimizer: {iterations: 500, seconds: 30}
disturbance: {mode: uniform, scale: 1.0, seed: 1}
