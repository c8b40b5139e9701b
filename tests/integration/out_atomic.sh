#!/usr/bin/env bash
# Usage: out_atomic.sh TUBEWALK DESIGN.json WORKDIR
# `export --out` and `sets --plot` written atomically (decision 114):
#   export: the two files appear together; files already in DIR keep their contents and time
#           stamps; a re-export of the same design rewrites nothing (time stamps unchanged); a
#           second writer (lock held) is refused with exit 2 and the directory's name.
#   sets --plot: the gnuplot scripts name the files relative to DIR (never the temporary
#           directory); a run whose gnuplot fails publishes nothing (no DIR, no temporary left).
set -u
tw="$1"; design="$2"; work="$3"
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work"; mkdir -p "$work" || fail "cannot create $work"
cd "$work" || fail "cannot enter $work"

# --- export ---------------------------------------------------------------------------------
mkdir exp
echo "the user's own file" > exp/keep.txt
touch -d "2001-02-03 04:05:06" exp/keep.txt
"$tw" export "$design" --out exp -q || fail "export exit $?"
[ -s exp/tw_design.h ] && [ -s exp/tw_design.c ] || fail "export: tw_design.h/.c missing"
[ "$(cat exp/keep.txt)" = "the user's own file" ] || fail "export: keep.txt changed"
[ "$(stat -c %Y exp/keep.txt)" = "$(date -d "2001-02-03 04:05:06" +%s)" ] || fail "export: keep.txt lost its time stamp"
ls -A | grep -q tubewalk-tmp && fail "export: temporary directory left behind: $(ls -A)"
# Same design again: nothing rewritten, so the firmware build does not recompile.
touch -d "2002-03-04 05:06:07" exp/tw_design.h exp/tw_design.c
"$tw" export "$design" --out exp -q || fail "second export exit $?"
want="$(date -d "2002-03-04 05:06:07" +%s)"
[ "$(stat -c %Y exp/tw_design.h)" = "$want" ] || fail "re-export: tw_design.h rewritten (time stamp changed)"
[ "$(stat -c %Y exp/tw_design.c)" = "$want" ] || fail "re-export: tw_design.c rewritten (time stamp changed)"
# A second writer of the same directory.
out="$(flock .exp.tubewalk-lock "$tw" export "$design" --out exp -q 2>&1)"; rc=$?
[ "$rc" = 2 ] || fail "locked export: exit $rc, expected 2: $out"
grep -Eq -- "--out: exp: is being written by another tubewalk process" <<<"$out" || fail "locked export message: $out"

# --- sets --plot ----------------------------------------------------------------------------
"$tw" sets "$design" --plot plots >/dev/null || fail "sets --plot exit $?"
ls plots/*.png >/dev/null 2>&1 || fail "sets --plot: no PNG in plots/"
for g in plots/*.gp; do
  grep -q "tubewalk-tmp" "$g" && fail "$g names the temporary directory"
  grep -Eq "^set output '[^/']+\.png'" "$g" || fail "$g: output not relative to DIR"
done
ls -A | grep -q tubewalk-tmp && fail "sets --plot: temporary directory left behind: $(ls -A)"
# gnuplot fails: nothing is published (before: a DIR with .dat/.gp files and no PNG).
mkdir fakebin
printf '#!/bin/sh\necho "fake gnuplot fails" >&2\nexit 1\n' > fakebin/gnuplot
chmod +x fakebin/gnuplot
PATH="$PWD/fakebin:$PATH" "$tw" sets "$design" --plot failed_plots >/dev/null 2>&1 && fail "sets with a failing gnuplot exited 0"
[ -e failed_plots ] && fail "a failed sets --plot left failed_plots: $(ls -A failed_plots)"
ls -A | grep -q tubewalk-tmp && fail "failed sets --plot left a temporary directory: $(ls -A)"
echo "ok"
