# A moving goal from 3 s to 4294967296 s every 2 s: about 2.1e9 goal events. The reader refuses it
# with the count and the rule (at most 10000 steps) instead of building them; the session-10 fuzz
# campaign found `tubewalk check` looping on this mutant of crazyflie_forward_moving_goal.yaml.
problem: ../../../examples/problems/crazyflie_forward_tube.yaml
start: {x: 0.0, z: 0.0}
goal: {x: 1.0, z: 0.0}
goal_free: [iz]
duration: {min: 10.0, max: 40.0}
planner: {type: none}
moving_goal: {from: 3.0, to: 4294967296, every: 2.0, start: {x: 1.0}, end: {x: 0.5}}
