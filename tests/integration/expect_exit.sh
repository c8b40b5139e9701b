#!/usr/bin/env bash
# Usage: expect_exit.sh CODE [--grep REGEX] [--grep-not REGEX] [--file PATH]... -- COMMAND...
# Runs COMMAND, passes when it exits with CODE, its output matches every REGEX and every PATH
# exists afterwards (and no line matches a --grep-not REGEX). Prints the command's output on failure.
set -u
want="$1"; shift
greps=(); nots=(); files=()
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do
  case "$1" in
    --grep) greps+=("$2"); shift 2 ;;
    --grep-not) nots+=("$2"); shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    *) echo "expect_exit.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
shift
out="$("$@" 2>&1)"; rc=$?
fail=0
if [ "$rc" != "$want" ]; then echo "exit code $rc, expected $want"; fail=1; fi
for g in "${greps[@]+"${greps[@]}"}"; do
  if ! grep -Eq -- "$g" <<<"$out"; then echo "output does not match: $g"; fail=1; fi
done
for g in "${nots[@]+"${nots[@]}"}"; do
  if grep -Eq -- "$g" <<<"$out"; then echo "output matches (it must not): $g"; fail=1; fi
done
for f in "${files[@]+"${files[@]}"}"; do
  if [ ! -s "$f" ]; then echo "missing or empty: $f"; fail=1; fi
done
if [ "$fail" != 0 ]; then echo "---- command: $*"; echo "$out" | tail -60; exit 1; fi
exit 0
