#!/usr/bin/env bash
# The main job: the most demanding certified mission, the paper's one-metre forward flight with the
# issue-13 targets (D = 1e-3 per sample on x, z, theta, v_f, v_u; peak speed 0.5 m/s; at least five
# consecutive samples in each side node) on the coarsest pitch ring that certifies them, the nodes
# {31, 0, 1} of a 32-cell ring (examples/missions/crazyflie_forward_32cells.yaml):
#  1. the partition graph of its problem,
#  2. the mission: LMI (9) design and tube sets with every part of W proved (RPI Z_x, tightened
#     constraints, X_f), Ipopt plan, closed-loop flight on the RK4 plant, report and plots in
#     out/crazyflie_forward_32cells/ (summary.json: the certification chain with its weakest link,
#     the walk and the dwell per node, peak speed, D, 0 violations, errors inside the tube, every
#     QP usable),
#  3. a 1000-run Monte-Carlo of the same mission on that design (random admissible initial errors
#     in Z_x ⊕ X_f, disturbances uniform in D and switching between its vertices) in
#     out/crazyflie_forward_32cells_mc/ (montecarlo.json: violations, tube exits, fallbacks, and the
#     QP acting: the samples whose nominal start x̄0 left 0, QP iterations max).
set -euo pipefail
cd "$(dirname "$0")/.."
build/bin/tubewalk graph examples/problems/crazyflie_forward_32cells.yaml
build/bin/tubewalk mission examples/missions/crazyflie_forward_32cells.yaml --out out/crazyflie_forward_32cells
build/bin/tubewalk montecarlo examples/missions/crazyflie_forward_32cells.yaml --runs 1000 --seed 1 \
  --design out/crazyflie_forward_32cells/design.json --out out/crazyflie_forward_32cells_mc
