#!/usr/bin/env bash
# One entry point for the README quick start and CI.
#   scripts/bootstrap.sh main   install deps, configure, build, run the main job (the paper's mission)
#   scripts/bootstrap.sh test   install deps, configure, build, run every test, then the ASan stage
#                               (scripts/asan-ci.sh ci: the CLI and every suite but the excluded
#                               labels under ASan+UBSan, clang-14, decisions 143 and 144;
#                               TUBEWALK_ASAN_MODE=unit only the core and runtime-loop unit
#                               suites; TUBEWALK_ASAN=0 skips it). The ASan tree is built at nice 19
#                               beside the Release build and tests (decisions 137, 144).
# Build tree: build/ (Release); the CLI ends up at build/bin/tubewalk.
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-main}"

bash scripts/install-deps.sh

preset=release
if [ "${CI:-}" = "true" ]; then preset=ci; fi
jobs="$(nproc 2>/dev/null || echo 2)"

# Each stage prints its wall and CPU time (bash's `time`: user and sys of everything it waited for).
TIMEFORMAT="bootstrap: release configure %0R s wall, %0U s user + %0S s sys"
time cmake --preset "$preset" >/dev/null

# The ASan+UBSan stage (decisions 113, 119, 137, 144) of `test`: its build runs at nice 19 beside
# the Release build and tests, so it takes only the CPU those leave idle (the build's serial tail
# and links, waits and the tail of ctest -j) and the Release tests keep their priority,
# timing-sensitive ones included; its tests run afterwards. The slow design fixtures of its quick
# tests come from the Release CLI (decision 143), which exists by the time they run.
asan_pid=""
asan_log="build/asan-build.log"
# The processes below $1 (the ASan build's subshell, its cmake, make and compilers).
tree_pids() {
  local p
  for p in "$@"; do
    echo "$p"
    # shellcheck disable=SC2046
    tree_pids $(ps -o pid= --ppid "$p" 2>/dev/null)
  done
}
# A failed Release stage (set -e) must not leave the ASan build running behind it.
stop_asan() { if [ -n "$asan_pid" ]; then kill $(tree_pids "$asan_pid") 2>/dev/null || true; fi; }
trap stop_asan EXIT
asan_mode="${TUBEWALK_ASAN_MODE:-ci}"
if [ "$what" = "test" ] && [ "${TUBEWALK_ASAN:-1}" != "0" ]; then
  (
    export TUBEWALK_SETUP_CLI="${TUBEWALK_SETUP_CLI:-$PWD/build/bin/tubewalk}"
    TIMEFORMAT="bootstrap: asan build (nice 19, beside the Release build and tests) %0R s wall, %0U s user + %0S s sys"
    time nice -n 19 bash scripts/asan-ci.sh "$asan_mode" build
  ) > "$asan_log" 2>&1 &
  asan_pid=$!
fi

# The CI preset adds -Werror on the same build/ tree.
TIMEFORMAT="bootstrap: release build %0R s wall, %0U s user + %0S s sys"
time cmake --build build -j"$jobs"

case "$what" in
  main)
    exec bash scripts/main-job.sh
    ;;
  test)
    rc=0
    TIMEFORMAT="bootstrap: release ctest %0R s wall, %0U s user + %0S s sys"
    time (cd build && ctest --output-on-failure -j"$jobs" --timeout 900) || rc=$?
    if [ -n "$asan_pid" ]; then
      # The Release tests are done: the rest of the build back at normal priority where allowed
      # (root, CAP_SYS_NICE; otherwise it stays at 19, which changes nothing on an idle machine).
      for p in $(tree_pids "$asan_pid"); do renice -n 0 -p "$p" >/dev/null 2>&1 || true; done
      asan_rc=0
      TIMEFORMAT="bootstrap: waited for the asan build %0R s"
      time wait "$asan_pid" || asan_rc=$?
      asan_pid=""
      cat "$asan_log"
      if [ "$asan_rc" -ne 0 ]; then
        echo "bootstrap: the ASan build failed (exit $asan_rc)"
        exit 1
      fi
      TIMEFORMAT="bootstrap: asan ctest %0R s wall, %0U s user + %0S s sys"
      time bash scripts/asan-ci.sh "$asan_mode" test || rc=1
    else
      bash scripts/asan-ci.sh "$asan_mode" || rc=1
    fi
    exit "$rc"
    ;;
  *)
    echo "usage: scripts/bootstrap.sh main|test" >&2
    exit 2
    ;;
esac
