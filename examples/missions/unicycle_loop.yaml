# Drive one loop around the whole heading ring (../problems/unicycle_ring.yaml): from rest at the
# origin facing +x (psi = 0) counter-clockwise around a circle of radius 0.5 m centred at (0, 0.5)
# back to rest at the origin with psi = 2 pi, so the walk visits the 8 heading nodes
# 0 1 2 3 4 5 6 7 0 (docs/results.md, "The whole ring: a slip unicycle"). Without waypoints the
# cheapest reference turns on the spot (psi from 0 to 2 pi at x = y = 0): the seven waypoints make
# it drive the loop, and the reference's lateral speed is held near 0 (|w_ref| <= 0.02 m/s) so
# that it drives like a car, heading along the path. The reference keeps |v|, |w| <= 0.15 m/s,
# |omega| <= 0.3 rad/s (u_center +- input_error of the problem); the loop is 3.1 m long.
name: unicycle_loop
problem: ../problems/unicycle_ring.yaml
workspace: [x, y]
start: {x: 0.0, y: 0.0, psi: 0.0}
goal: {x: 0.0, y: 0.0, psi: 6.283185307179586}
waypoints:
  - {at: 0.125, x: 0.3536, y: 0.1464}
  - {at: 0.250, x: 0.5000, y: 0.5000}
  - {at: 0.375, x: 0.3536, y: 0.8536}
  - {at: 0.500, x: 0.0000, y: 1.0000}
  - {at: 0.625, x: -0.3536, y: 0.8536}
  - {at: 0.750, x: -0.5000, y: 0.5000}
  - {at: 0.875, x: -0.3536, y: 0.1464}
duration: {min: 20.0, max: 60.0}
input_bounds: {w: [-0.02, 0.02]}
weights:
  state: {psi: 0.0}
  input: {v: 1.0, w: 10.0, omega: 1.0}
  time: 0.05
substeps: 10
planner: {type: none}
optimizer: {iterations: 500, seconds: 30, coarse_intervals: 40}
disturbance: {mode: uniform, scale: 1.0, seed: 1}
