#!/usr/bin/env bash
# The main job: the paper's CrazyFlie problem. Grows with the project (see README).
set -euo pipefail
cd "$(dirname "$0")/.."
build/bin/tubewalk graph examples/problems/crazyflie_forward.yaml
