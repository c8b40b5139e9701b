# The forward mission (crazyflie_forward.yaml) with two goal changes in flight (issue 18,
# docs/mission-format.md): at 4 s the hover goal moves back to x = 0.6 m, at 12 s on to 0.9 m. The
# online planner replans beside the loop on its own thread, Ipopt stopped at 1.5 s of wall time;
# the loop runs at T_s in real time (replan.time_scale: 1 wall s per simulated s), so the splice
# sample is 1.6 s of flight after the change.
name: crazyflie_forward_goal_changes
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
goal_changes:
  - {at: 4.0, goal: {x: 0.6}}
  - {at: 12.0, goal: {x: 0.9}}
replan: {deadline: 1.5, latency_margin: 0.1, min_duration: 2.0, time_scale: 1.0}
