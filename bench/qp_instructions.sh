#!/usr/bin/env bash
# Instructions per QP solve (per-step load + solve, callgrind instrumentation on only there) on
# the shared drone family. Prints `cold <instructions/solve>` and `warm <instructions/solve>`.
#   bench/qp_instructions.sh [BUILD_DIR] [N=6] [hard|soft] [double|float]
#   bench/qp_instructions.sh BUILD_DIR all     # every N in {6,10,20} x {hard,soft} x {double,float}:
#                                              # one line "N term scalar cold <i> warm <i>" each
# BUILD_DIR defaults to ./build; it must contain bin/tubewalk_bench_qp_callgrind (Release).
set -euo pipefail
build=${1:-build}
if [[ "${2:-}" == all ]]; then
  for N in 6 10 20; do for term in hard soft; do for scalar in double float; do
    echo "$N $term $scalar $("$0" "$build" "$N" "$term" "$scalar" 2>/dev/null | tr '\n' ' ')"
  done; done; done
  exit 0
fi
N=${2:-6}
term=${3:-hard}
scalar=${4:-double}
bin="$build/bin/tubewalk_bench_qp_callgrind"
[[ -x "$bin" ]] || { echo "missing $bin (cmake --build $build --target tubewalk_bench_qp_callgrind)" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "valgrind not found" >&2; exit 2; }
for mode in cold warm; do
  log=$(mktemp)
  valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file=/dev/null \
    "$bin" "$N" "$term" "$mode" "$scalar" >"$log.out" 2>"$log" || { cat "$log.out" "$log" >&2; rm -f "$log" "$log.out"; exit 1; }
  total=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$log" | tail -1)
  solves=$(sed -n 's/^solves \([0-9]*\).*/\1/p' "$log.out")
  echo "$mode $(( total / solves ))"
  sed 's/^/# /' "$log.out" >&2
  rm -f "$log" "$log.out"
done
