# The hover goal lies inside an obstacle: `tubewalk plan` must exit 3 with invalid_goal.
problem: ../../../examples/problems/crazyflie_forward.yaml
goal: {x: 1.0, z: 0.0}
goal_free: [iz]
obstacles:
  - {name: rock, circle: {center: [1.0, 0.0], radius: 0.1}}
duration: {min: 10.0, max: 40.0}
planner: {type: sst, iterations: 2000, seconds: 10}
