#!/usr/bin/env bash
# One entry point for the README quick start and CI.
#   scripts/bootstrap.sh main   install deps, configure, build, run the main job (the paper's mission)
#   scripts/bootstrap.sh test   install deps, configure, build, run every test, then the ASan stage
#                               (scripts/asan-ci.sh unit: the core and runtime-loop unit suites;
#                               TUBEWALK_ASAN_MODE=ci the extended stage, the CLI and every suite
#                               but the excluded labels, ~45 min cold on 2 cores, decision 142;
#                               TUBEWALK_ASAN=0 skips it). The ASan tree is built at nice 19
#                               while the Release tests run (decision 137).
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
# The CI preset adds -Werror on the same build/ tree.
TIMEFORMAT="bootstrap: release build %0R s wall, %0U s user + %0S s sys"
time cmake --build build -j"$jobs"

case "$what" in
  main)
    exec bash scripts/main-job.sh
    ;;
  test)
    rc=0
    asan_mode="${TUBEWALK_ASAN_MODE:-unit}"
    # The ASan+UBSan stage (decisions 113, 119, 137): its build runs at nice 19 beside the Release
    # tests, so it takes only the CPU those leave idle (waits, the tail of ctest -j) and the
    # Release tests keep their priority, timing-sensitive ones included; its tests run afterwards.
    asan_pid=""
    asan_log="build/asan-build.log"
    if [ "${TUBEWALK_ASAN:-1}" != "0" ]; then
      (
        TIMEFORMAT="bootstrap: asan build (nice 19, beside the Release tests) %0R s wall, %0U s user + %0S s sys"
        time nice -n 19 bash scripts/asan-ci.sh "$asan_mode" build
      ) > "$asan_log" 2>&1 &
      asan_pid=$!
    fi
    TIMEFORMAT="bootstrap: release ctest %0R s wall, %0U s user + %0S s sys"
    time (cd build && ctest --output-on-failure -j"$jobs" --timeout 900) || rc=$?
    if [ -n "$asan_pid" ]; then
      # The Release tests are done: the rest of the build back at normal priority where allowed
      # (root, CAP_SYS_NICE; otherwise it stays at 19, which changes nothing on an idle machine).
      renice_tree() {
        local p
        for p in "$@"; do
          renice -n 0 -p "$p" >/dev/null 2>&1 || true
          # shellcheck disable=SC2046
          renice_tree $(ps -o pid= --ppid "$p" 2>/dev/null)
        done
      }
      renice_tree "$asan_pid"
      asan_rc=0
      TIMEFORMAT="bootstrap: waited for the asan build %0R s"
      time wait "$asan_pid" || asan_rc=$?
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
