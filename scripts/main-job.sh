#!/usr/bin/env bash
# The main job: the paper's CrazyFlie problem and its one-metre forward flight.
#  1. the partition graph of the forward problem (cells {7, 0, 1}),
#  2. the mission: LMI (9) design, Ipopt plan, closed-loop flight, report and plots in
#     out/crazyflie_forward/.
# The tube sets of the forward problem are proved infeasible today (docs/results.md), so the flight
# runs with --no-sets (untightened constraints) and its summary says `certified: false`.
set -euo pipefail
cd "$(dirname "$0")/.."
build/bin/tubewalk graph examples/problems/crazyflie_forward.yaml
build/bin/tubewalk mission examples/missions/crazyflie_forward.yaml --out out/crazyflie_forward --no-sets
