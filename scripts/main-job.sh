#!/usr/bin/env bash
# The main job: the paper's CrazyFlie one-metre forward flight.
#  1. the partition graph of the tube problem (32 pitch cells, the central cell as the node),
#  2. the mission: LMI (9) design and tube sets (RPI Z_x, tightened constraints, X_f), Ipopt plan,
#     closed-loop flight on the RK4 plant, report and plots in out/crazyflie_forward/
#     (summary.json: the certification chain with its weakest link, 0 violations, errors inside the
#     tube, every QP usable).
set -euo pipefail
cd "$(dirname "$0")/.."
build/bin/tubewalk graph examples/problems/crazyflie_forward_tube.yaml
build/bin/tubewalk mission examples/missions/crazyflie_forward.yaml --out out/crazyflie_forward
