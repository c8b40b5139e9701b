# A small envelope study for ctest (example.study_envelope_tiny): the disturbance scale of the
# pendulum problem for two phi-error bounds, and the coarsest ring with nodes {n-1, 0, 1}.
type: envelope
title: tiny envelope (pendulum)
problem: envelope_tiny_problem.yaml
disturbance: {lower: 1, upper: 16, tolerance: 0.1, log: true}
cells: {values: [4, 16], use: [-1, 0, 1]}
grid:
  - {parameter: bounds.state_error.phi, values: [0.3, 0.4]}
