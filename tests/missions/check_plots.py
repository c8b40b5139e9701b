#!/usr/bin/env python3
"""Checks the gnuplot scripts and log.csv a `tubewalk mission` run wrote (issue 16), not pixels:

- log.csv has the QP's x̄₀ and ū₀ columns (xbar0_<state>, ubar0_<input>), finite on usable samples;
- states.gp draws the tube (filledcurves around x_ref + x̄₀), labels every axis with its unit, puts the
  walk (node over time) in a panel under the states; trajectory.gp draws the tube boxes on an
  equal-scale x–z path;
- every curve and bound line of states.gp, inputs.gp and tube.gp lies inside its panel's yrange
  (each `using 1:EXPR` evaluated on the data rows, every constant line compared).

Usage: check_plots.py DIR [--tube]   (--tube: the design has tube sets, so the tube must be drawn)
"""
import csv
import math
import os
import re
import sys


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def rows_of(path):
    with open(path, newline="") as f:
        r = list(csv.reader(f))
    def num(v):
        try:
            return float(v)
        except ValueError:  # status words
            return math.nan

    return r[0], [[num(v) for v in row] for row in r[1:]]


def check_ranges(d, script):
    text = open(os.path.join(d, script)).read()
    yrange = None
    plots = 0
    for line in text.splitlines():
        m = re.match(r"set yrange \[([^:\]]+):([^\]]+)\]", line)
        if m:
            yrange = (float(m.group(1)), float(m.group(2)))
            continue
        if not line.startswith("plot "):
            continue
        plots += 1
        if "with steps" in line:  # the walk panel: its own integer range
            continue
        if yrange is None:
            fail(f"{script}: a plot without a yrange: {line[:80]}")
        lo, hi = yrange
        for clause in line[5:].split(", "):
            m = re.match(r"'([^']+)' every \S+ using (\S+)", clause)
            if m:
                _, rows = rows_of(os.path.join(d, m.group(1)))
                for expr in m.group(2).split(":")[1:]:
                    # a bare number is a column (gnuplot `using 1:8`), $N inside an expression too
                    code = f"row[{expr}-1]" if expr.isdigit() else re.sub(r"\$(\d+)", r"row[\1-1]", expr)
                    for row in rows:
                        v = eval(code, {}, {"row": row})
                        if math.isfinite(v) and not lo <= v <= hi:
                            fail(f"{script}: {expr} = {v} outside the frame [{lo}, {hi}]")
                continue
            m = re.match(r"(-?[0-9.eE+-]+) with lines", clause)
            if m and not lo < float(m.group(1)) < hi:
                fail(f"{script}: the line at {m.group(1)} is on or outside the frame [{lo}, {hi}]")
    if plots == 0:
        fail(f"{script}: no plot command")
    return text


def main():
    d = sys.argv[1]
    want_tube = "--tube" in sys.argv
    header, rows = rows_of(os.path.join(d, "log.csv"))
    states = [h[2:] for h in header if h.startswith("x_") and not h.startswith("x_ref_")]
    inputs = [h[2:] for h in header if h.startswith("u_") and not h.startswith("u_ref_")]
    for s in states:
        if "xbar0_" + s not in header:
            fail(f"log.csv has no xbar0_{s} column: {header}")
    for u in inputs:
        if "ubar0_" + u not in header:
            fail(f"log.csv has no ubar0_{u} column: {header}")
    col = header.index("xbar0_" + states[0])
    finite = sum(1 for r in rows if math.isfinite(r[col]))
    if finite < 0.9 * len(rows):
        fail(f"x̄₀ finite on only {finite}/{len(rows)} samples")

    states_gp = check_ranges(d, "states.gp")
    check_ranges(d, "inputs.gp")
    tube_gp = check_ranges(d, "tube.gp")
    for s in states:
        if not re.search(r"set ylabel '" + re.escape(s.replace("_", "\\_")) + r" \[[^\]]+\]'", states_gp):
            fail(f"states.gp: no ylabel with a unit for {s}")
    if "set xlabel 't [s]'" not in states_gp:
        fail("states.gp: no time axis label")
    if "with steps" not in states_gp or "walk" not in states_gp:
        fail("states.gp: no walk panel (node over time)")
    traj = open(os.path.join(d, "trajectory.gp")).read()
    if "set size ratio -1" not in traj:
        fail("trajectory.gp: the x-z path is not drawn with equal scales")
    if want_tube:
        if states_gp.count("filledcurves") < len(states):
            fail("states.gp: the tube is not drawn around every state")
        if "boxxyerror" not in traj:
            fail("trajectory.gp: no tube on the path")
        if "filledcurves" not in tube_gp:
            fail("tube.gp: no tube around the nominal error")
    print(f"ok: {len(states)} states, {len(inputs)} inputs, {len(rows)} samples, x̄₀ finite on {finite}")


main()
