#!/usr/bin/env bash
# The ASan+UBSan stage of CI (docs/decisions.md 95, 113), in build-asan/ (preset asan):
#   scripts/asan-ci.sh        the CLI and every test executable not labelled slow built under
#                             ASan+UBSan (target tubewalk_ci_build, decision 119), and every suite
#                             but the labels fuzz (own clang tree, decision 77), slow (the long
#                             numerical suites, decision 113), firmware, cluster, packaging and
#                             python (other toolchains, daemons or interpreters; not built by the
#                             preset) — what bootstrap.sh test runs (ctest preset asan-ci)
#   scripts/asan-ci.sh unit   only the core and runtime-loop unit suites (label asan-unit; a quick
#                             local check, ~2 executables)
#   scripts/asan-ci.sh full   every suite of the preset, the slow ones included (ctest preset asan)
# A second argument runs one half: `build` (configure and build only) or `test` (ctest only, on a
# tree built before); bootstrap.sh test builds while the Release tests run (decision 137).
# TUBEWALK_ASAN=0 skips the stage.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-ci}"
step="${2:-all}"
case "$step" in all|build|test) ;; *) echo "usage: scripts/asan-ci.sh [ci|unit|full] [build|test]" >&2; exit 2 ;; esac
if [ "${TUBEWALK_ASAN:-1}" = "0" ]; then
  echo "asan-ci: skipped (TUBEWALK_ASAN=0)"
  exit 0
fi
jobs="$(nproc 2>/dev/null || echo 2)"
launcher=()
# A launcher given in the environment (CMAKE_CXX_COMPILER_LAUNCHER, read by CMake) wins.
if [ -z "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ] && command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
targets=()  # all: the CLI and every test executable (the preset builds no bench, no Python module)
preset=asan-ci
case "$mode" in
  ci) targets=(--target tubewalk_ci_build) ;;
  unit) targets=(--target tubewalk_core_tests tubewalk_runtime_loop_tests); preset=asan-unit ;;
  full) preset=asan ;;
  *) echo "usage: scripts/asan-ci.sh [ci|unit|full]" >&2; exit 2 ;;
esac
start=$(date +%s)
# The slow design fixtures of quick tests run with the Release CLI when build/ has one (decision
# 143): the preset leaves `slow` out, their quick dependants still run under the sanitizers.
# TUBEWALK_SETUP_CLI in the environment wins (bootstrap.sh names build/'s before it is built).
setup_cli="${TUBEWALK_SETUP_CLI:-}"
if [ -z "$setup_cli" ] && [ -x build/bin/tubewalk ]; then setup_cli="$PWD/build/bin/tubewalk"; fi
if [ "$step" != "test" ]; then
  cmake --preset asan "${launcher[@]}" -DTUBEWALK_SETUP_CLI="$setup_cli" >/dev/null
  cmake --build build-asan -j"$jobs" "${targets[@]+"${targets[@]}"}"
fi
built=$(date +%s)
if [ "$step" = "build" ]; then
  echo "asan-ci ($mode): build $((built - start)) s"
  exit 0
fi
# Leaks are findings too; the first report fails its test.
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
rc=0
ctest --preset "$preset" -j"$jobs" --timeout 900 || rc=$?
if [ "$step" = "test" ]; then
  echo "asan-ci ($mode): tests $(( $(date +%s) - built )) s (ctest preset $preset)"
else
  echo "asan-ci ($mode): build $((built - start)) s, tests $(( $(date +%s) - built )) s (ctest preset $preset)"
fi
exit "$rc"
