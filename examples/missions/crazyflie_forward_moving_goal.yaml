# The forward mission (crazyflie_forward.yaml) with a moving goal (issue 18, docs/mission-format.md):
# from 3 s to 11 s, every 2 s, the hover goal steps along the line from x = 1.0 m to 0.5 m. The
# online planner replans beside the loop on its own thread, Ipopt stopped at 1.5 s of wall time;
# the loop runs at T_s in real time (replan.time_scale: 1 wall s per simulated s).
name: crazyflie_forward_moving_goal
problem: ../problems/crazyflie_forward_tube.yaml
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
moving_goal: {from: 3.0, to: 11.0, every: 2.0, start: {x: 1.0}, end: {x: 0.5}}
replan: {deadline: 1.5, latency_margin: 0.1, min_duration: 2.0, time_scale: 1.0}
