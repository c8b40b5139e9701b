# One metre forward in 3 s while the reference keeps |v_f| <= 0.06 m/s (at most 0.18 m): no
# reference exists. `tubewalk plan` exits 3 and names the bounds that hold the optimiser's last
# iterate (v_f at 0.06, from state_bounds.v_f) and the final time at its maximum (issue 16).
problem: ../../../examples/problems/crazyflie_forward_tube.yaml
goal: {x: 1.0, z: 0.0}
goal_free: [iz]
duration: {min: 3.0, max: 3.0}
state_bounds:
  theta: [-0.2, 0.2]
  v_f: [-0.06, 0.06]
  v_u: [-0.06, 0.06]
planner: {type: none}
optimizer: {iterations: 100, seconds: 10}
