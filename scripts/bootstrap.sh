#!/usr/bin/env bash
# One entry point for the README quick start and CI.
#   scripts/bootstrap.sh main   install deps, configure, build, run the main job (the paper's mission)
#   scripts/bootstrap.sh test   install deps, configure, build, run every test
# Build tree: build/ (Release); the CLI ends up at build/bin/tubewalk.
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-main}"

bash scripts/install-deps.sh

preset=release
if [ "${CI:-}" = "true" ]; then preset=ci; fi
jobs="$(nproc 2>/dev/null || echo 2)"

cmake --preset "$preset" >/dev/null
# The CI preset adds -Werror on the same build/ tree.
cmake --build build -j"$jobs"

case "$what" in
  main)
    exec bash scripts/main-job.sh
    ;;
  test)
    cd build
    exec ctest --output-on-failure -j"$jobs" --timeout 900
    ;;
  *)
    echo "usage: scripts/bootstrap.sh main|test" >&2
    exit 2
    ;;
esac
