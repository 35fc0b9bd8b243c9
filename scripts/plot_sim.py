#!/usr/bin/python3
"""Draws the output of `fmpc sim` (docs/closed_loop.md): seen from above, the nominal footprints
(dashed), the achieved ones (solid), the DCM, its reference, the VRP reference, the applied CoP
and CMP; and the x and y components over time with the pushes shaded. The reduced-order
simulator is a point-mass model: the title says so.

usage: /usr/bin/python3 scripts/plot_sim.py DIR   (reads DIR/timeseries.csv, DIR/summary.json,
       DIR/sim_meta.json; writes DIR/sim.png and DIR/sim.svg)

Needs matplotlib (Debian: python3-matplotlib, under /usr/bin/python3).
"""
import csv
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon
except ImportError as exc:
    sys.stderr.write("plot_sim.py: matplotlib is not available: %s\n" % exc)
    sys.exit(3)

SIDE_COLOR = {"left": "tab:blue", "right": "tab:red"}


def sole_corners(x, y, yaw, sole, side):
    y_min, y_max = sole["y_min"], sole["y_max"]
    if side == "right":
        y_min, y_max = -y_max, -y_min
    c, s = math.cos(yaw), math.sin(yaw)
    local = [(sole["x_min"], y_min), (sole["x_max"], y_min), (sole["x_max"], y_max),
             (sole["x_min"], y_max)]
    return [(x + c * u - s * v, y + s * u + c * v) for u, v in local]


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    d = sys.argv[1]
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(d, "sim_meta.json")) as f:
        meta = json.load(f)
    with open(os.path.join(d, "timeseries.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    col = lambda name: [float(r[name]) for r in rows]
    t = col("t")
    sole = meta["sole"]

    fig = plt.figure(figsize=(12, 7))
    top = fig.add_subplot(1, 2, 1)
    for side, key in (("left", "initial_left"), ("right", "initial_right")):
        x, y, yaw = meta[key]
        top.add_patch(Polygon(sole_corners(x, y, yaw, sole, side), closed=True, fill=False,
                              edgecolor=SIDE_COLOR[side], lw=1.0))
    for st in summary["steps"]:
        color = SIDE_COLOR[st["side"]]
        x, y, yaw = st["nominal"]
        top.add_patch(Polygon(sole_corners(x, y, yaw, sole, st["side"]), closed=True, fill=False,
                              edgecolor=color, ls="--", lw=0.8))
        if st["achieved"][0] is not None:
            x, y, yaw = st["achieved"]
            top.add_patch(Polygon(sole_corners(x, y, yaw, sole, st["side"]), closed=True,
                                  fill=False, edgecolor=color, lw=1.6))
            top.annotate(str(st["index"]), (x, y), fontsize=7, ha="center", va="center")
    top.plot(col("dcm_ref_x"), col("dcm_ref_y"), color="0.5", ls="--", lw=1.0, label="DCM ref")
    top.plot(col("dcm_x"), col("dcm_y"), color="k", lw=1.4, label="DCM")
    top.plot(col("vrp_x"), col("vrp_y"), color="tab:orange", lw=0.8, label="VRP ref")
    top.plot(col("cop_x"), col("cop_y"), color="tab:green", lw=0.8, label="CoP")
    top.plot(col("cmp_x"), col("cmp_y"), color="tab:purple", lw=0.8, ls=":", label="CMP")
    top.plot(col("com_x"), col("com_y"), color="tab:brown", lw=0.8, label="CoM")
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.legend(fontsize=7, loc="best")
    top.grid(True, lw=0.3)

    for i, axis in enumerate(("x", "y")):
        ax = fig.add_subplot(2, 2, 2 + 2 * i)
        ax.plot(t, col("dcm_ref_" + axis), color="0.5", ls="--", lw=1.0, label="DCM ref")
        ax.plot(t, col("dcm_" + axis), color="k", lw=1.2, label="DCM")
        ax.plot(t, col("vrp_" + axis), color="tab:orange", lw=0.8, label="VRP ref")
        ax.plot(t, col("cop_" + axis), color="tab:green", lw=0.8, label="CoP")
        ax.plot(t, col("cmp_" + axis), color="tab:purple", lw=0.8, ls=":", label="CMP")
        for p in meta["pushes"]:
            ax.axvspan(p["start"], p["start"] + p["duration"], color="tab:red", alpha=0.2)
        if summary["fell"]:
            ax.axvline(summary["fall_time_s"], color="tab:red", lw=1.0)
        ax.set_ylabel(axis + " [m]")
        ax.grid(True, lw=0.3)
        if i == 0:
            ax.legend(fontsize=7, loc="best")
        else:
            ax.set_xlabel("t [s]")
    status = ("FELL at %.2f s (%s)" % (summary["fall_time_s"], summary["fall_reason"])
              if summary["fell"] else "kept walking")
    fig.suptitle("%s, %s, %s: %s; max step adjustment %.3f m\n(%s)" %
                 (summary["scenario"], summary["controller"], meta["robot"], status,
                  summary["max_step_adjustment_m"], meta["model"]), fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "sim.png"), dpi=120)
    fig.savefig(os.path.join(d, "sim.svg"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
