#!/usr/bin/env python3
"""Design a custom partition from Python and plot the velocity range it certifies.

The forward sector of the CrazyFlie pitch angle is split into cells that are fine around hover
(theta = 0) and coarse further out. For a velocity bound |v_f|, |v_u| <= v of the Jacobian region
(bounds.jacobian_ranges) the script designs the gains (LMI (9), no tube sets) and bisects for the
largest certified v; the plot shows the worst certificate margin over v with the certified range.

    PYTHONPATH=build/python python3 examples/python/certified_velocity_range.py --out vrange.png
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import tubewalk  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
BOUNDARIES = [-0.6, -0.2, -0.05, 0.05, 0.2, 0.6]   # rad: 5 cells, 0.1 rad wide around hover


def problem_text(v_max, boundaries=BOUNDARIES):
    """The forward-sector problem (examples/studies/forward_sector.yaml) with this partition and
    velocity bound."""
    with open(os.path.join(HERE, "..", "studies", "forward_sector.yaml")) as f:
        lines = [line for line in f.read().splitlines() if not line.lstrip().startswith("#")]
    out = []
    skip = False
    for line in lines:
        if line.startswith("partition:"):
            out += ["partition:", "  coordinate: theta", "  wrap: false",
                    f"  boundaries: [{', '.join(repr(b) for b in boundaries)}]", "  edges: {rate_bound: 3.0}"]
            skip = True
            continue
        if skip and line.startswith("  "):
            continue
        skip = False
        if "jacobian_ranges" in line:
            line = f"  jacobian_ranges: {{v_f: [{-v_max}, {v_max}], v_u: [{-v_max}, {v_max}]}}"
        out.append(line)
    return "\n".join(out) + "\n"


def margin(v_max):
    p = tubewalk.parse_problem(problem_text(v_max), f"custom partition, |v| <= {v_max} m/s")
    d = tubewalk.design(p, sets=False)
    return d.feasible, d.certificate["worst_margin"], p


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="certified_velocity_range.png")
    ap.add_argument("--quick", action="store_true", help="two bisection steps (ctest)")
    args = ap.parse_args()

    ok0, m0, p = margin(0.1)
    print(f"{len(p.graph)} cells, {len(p.graph.edges)} edges; |v| <= 0.1 m/s: certified {ok0}, margin {m0:.3g}")
    samples = [(0.1, ok0, m0)]
    lo, hi = (0.1, 5.0) if ok0 else (0.0, 0.1)
    failed = None if ok0 else 0.1
    for _ in range(1 if args.quick else 6):
        mid = 0.5 * (lo + hi)
        ok, m, _ = margin(mid)
        samples.append((mid, ok, m))
        print(f"|v| <= {mid:.3f} m/s: certified {ok}, margin {m:.3g}")
        lo, hi = (mid, hi) if ok else (lo, mid)
        if not ok:
            failed = mid
    print(f"largest certified velocity bound found: {lo:.3f} m/s"
          + (f" (not certified at {failed:.3f} m/s)" if failed is not None else " (no failure within the bracket)"))

    samples.sort()
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot([s[0] for s in samples], [s[2] for s in samples], "o-", color="#1f77b4", label="worst LMI margin")
    for v, ok, m in samples:
        ax.plot(v, m, "o", color="green" if ok else "red")
    ax.axvspan(0.0, lo, color="green", alpha=0.15, label=f"certified: |v| <= {lo:.2f} m/s")
    ax.axhline(0.0, color="black", lw=0.8)
    ax.set_xlabel("velocity bound |v_f|, |v_u| of the Jacobian region [m/s]")
    ax.set_ylabel("worst certificate margin")
    ax.set_title(f"custom partition {BOUNDARIES} rad")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
