# Swing the pendulum (../problems/pendulum_swing.yaml) from the equilibrium phi = -0.7 rad to the
# equilibrium phi = +0.7 rad through the cells 14, 15, 0, 1, 2 of its 16-cell ring (docs/results.md).
# The pendulum has no position: the workspace (plots) is the phase plane (phi, phi_dot).
name: pendulum_swing
problem: ../problems/pendulum_swing.yaml
workspace: [phi, phi_dot]
start: {phi: -0.7}
goal: {phi: 0.7}
duration: {min: 2.0, max: 6.0}
weights:
  state: {phi: 0.0, phi_dot: 0.1}
  input: {tau: 0.01}
  time: 0.1
substeps: 10
planner: {type: none}
optimizer: {iterations: 300, seconds: 20, coarse_intervals: 40}
disturbance: {mode: uniform, scale: 1.0, seed: 1}
