#!/usr/bin/env bash
# One entry point for the README quick start and CI.
#   scripts/bootstrap.sh main   install deps, configure, build, run the main job (the paper's mission)
#   scripts/bootstrap.sh test   install deps, configure, build, run every test, then the ASan stage
#                               (scripts/asan-ci.sh unit; TUBEWALK_ASAN_MODE=ci the extended one,
#                               TUBEWALK_ASAN=0 skips it)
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
    rc=0
    (cd build && ctest --output-on-failure -j"$jobs" --timeout 900) || rc=$?
    # The core and runtime-loop unit suites again under ASan+UBSan (decisions 105, 119: the extended
    # stage of decision 113, `TUBEWALK_ASAN_MODE=ci`, measured too costly for CI's 30 minutes even
    # with the -O1 -g1 build; TUBEWALK_ASAN=0 skips).
    bash scripts/asan-ci.sh "${TUBEWALK_ASAN_MODE:-unit}" || rc=1
    exit "$rc"
    ;;
  *)
    echo "usage: scripts/bootstrap.sh main|test" >&2
    exit 2
    ;;
esac
