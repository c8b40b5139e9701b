#!/usr/bin/env bash
# The ASan+UBSan stage of CI (docs/decisions.md 95), in build-asan/ (preset asan):
#   scripts/asan-ci.sh        the unit suites labelled asan-unit (core: readers, sets, artifact,
#                             output directories; the runtime loop: scheduler, tube MPC step, closed
#                             loop) — what bootstrap.sh test runs
#   scripts/asan-ci.sh full   also the CLI and the tests labelled asan-cli (graph, the CLI's readers
#                             and input errors, simulate, --out locking, an infeasible plan, one
#                             whole mission)
# Every suite: `cmake --preset asan && cmake --build build-asan && ctest --preset asan` (a
# developer machine; a second full build does not fit CI's budget). TUBEWALK_ASAN=0 skips.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-unit}"
if [ "${TUBEWALK_ASAN:-1}" = "0" ]; then
  echo "asan-ci: skipped (TUBEWALK_ASAN=0)"
  exit 0
fi
jobs="$(nproc 2>/dev/null || echo 2)"
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
targets=(tubewalk_core_tests tubewalk_runtime_loop_tests)
preset=asan-ci
if [ "$mode" = "full" ]; then
  targets+=(tubewalk_graph_tests tubewalk_cli tubewalk_graph_cli_tests tubewalk_runtime_cli_tests)
  preset=asan-ci-full
fi
start=$(date +%s)
cmake --preset asan "${launcher[@]}" >/dev/null
cmake --build build-asan -j"$jobs" --target "${targets[@]}"
built=$(date +%s)
# Leaks are findings too; the first report fails its test.
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
rc=0
ctest --preset "$preset" -j"$jobs" --timeout 900 || rc=$?
echo "asan-ci ($mode): build $((built - start)) s, tests $(( $(date +%s) - built )) s"
exit "$rc"
