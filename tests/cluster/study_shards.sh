#!/usr/bin/env bash
# Usage: study_shards.sh TUBEWALK STUDY.yaml WORKDIR [N]
# Runs STUDY.yaml (--quick) once unsharded and as N shards (default 4) joined by study-merge,
# and passes when every output but the wall-time file is identical byte for byte.
set -eu
tw="$1"; study="$2"; work="$3"; n="${4:-4}"
rm -rf "$work"; mkdir -p "$work"
"$tw" study "$study" --quick --quiet --out "$work/whole" >"$work/whole.txt"
dirs=()
for ((i = 0; i < n; i++)); do
  "$tw" study "$study" --quick --quiet --shard "$i/$n" --out "$work/shard-$i" >"$work/shard-$i.txt"
  dirs+=("$work/shard-$i")
done
"$tw" study-merge "${dirs[@]}" --out "$work/merged" >"$work/merged.txt"
fail=0
for f in study.csv study.md study.png study.gp study_plot.dat; do
  if [ ! -s "$work/whole/$f" ]; then echo "missing or empty: $work/whole/$f"; fail=1; continue; fi
  if ! cmp "$work/whole/$f" "$work/merged/$f"; then echo "differs: $f"; fail=1; fi
done
# A missing shard is an error (exit 2), not a smaller table.
if "$tw" study-merge "${dirs[@]:1}" --out "$work/incomplete" >"$work/incomplete.txt" 2>&1; then
  echo "study-merge accepted an incomplete set of shards"; fail=1
elif ! grep -q "is missing" "$work/incomplete.txt"; then
  echo "study-merge without shard 0 did not say what is missing:"; cat "$work/incomplete.txt"; fail=1
fi
if [ "$fail" != 0 ]; then cat "$work"/*.txt; exit 1; fi
echo "study: $n shards merged byte for byte ($(wc -l <"$work/whole/study.csv") csv lines)"
