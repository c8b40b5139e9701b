#!/usr/bin/env python3
"""Fly the paper's forward mission from Python and plot the tube.

tubewalk.mission() runs what `tubewalk mission` runs (design with tube sets, plan, closed-loop
flight with disturbances, report); the script plots every state's tracking error x - x_ref
against the guaranteed bound dX and the half-width of the RPI tube Z_x.

    PYTHONPATH=build/python python3 examples/python/fly_forward_mission.py --out tube.png
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import tubewalk  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mission", default=os.path.join(HERE, "..", "missions", "crazyflie_forward.yaml"))
    ap.add_argument("--out", default="forward_tube.png")
    ap.add_argument("--extra-samples", type=int, default=50)
    args = ap.parse_args()

    r = tubewalk.mission(args.mission, extra_samples=args.extra_samples, progress=print)
    if r["exit_code"] != 0:
        raise SystemExit(f"mission failed: {r['stderr']}")
    s, log = r["summary"], r["log"]
    print(f"certified {s['certified']}, {s['samples']} samples, state violations {s['state_constraint_violations']}, "
          f"tube exits {s['tube_exits']}")
    names = log["state_names"]
    err = log["x"] - log["x_ref"]
    theta = names.index("theta")
    err[:, theta] = (err[:, theta] + np.pi) % (2 * np.pi) - np.pi
    fig, axes = plt.subplots(3, 2, figsize=(10, 8), sharex=True)
    for i, ax in enumerate(axes.flat[: len(names)]):
        n = names[i]
        ax.plot(log["t"], err[:, i], color="#1f77b4", lw=1.2, label="x - x_ref")
        b = s["tube_bound"][n]
        ax.axhline(b, color="red", lw=1, label="bound dX")
        ax.axhline(-b, color="red", lw=1)
        if "rpi_half_width" in s:
            z = s["rpi_half_width"][n]
            ax.fill_between(log["t"], -z, z, color="orange", alpha=0.25, label="RPI tube Z_x (box)")
        ax.set_title(n)
    axes.flat[0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(f"forward mission: tracking error and tube (certified {s['certified']})")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
