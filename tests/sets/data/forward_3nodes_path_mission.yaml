# The three-node forward mission (examples/missions/crazyflie_forward_3nodes.yaml) on the path graph
# 63 <-> 0 <-> 1 with per-node tubes (forward_3nodes_path.yaml, decision 131): the walk must follow the
# path and the flight leave no node's tube (tests/integration: mission.per_node_tubes).
name: forward_3nodes_path_per_node
problem: forward_3nodes_path.yaml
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
