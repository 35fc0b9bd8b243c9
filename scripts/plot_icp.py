#!/usr/bin/python3
"""Draws the output of `fmpc plan-icp`: the footstep plan seen from above, with each
sole drawn as a rectangle rotated by the foot's yaw, the ICP, CMP and CoM reference paths and
the ICP corner points; and the x and y components of the references over time, with the swing
phases shaded.

usage: /usr/bin/python3 scripts/plot_icp.py DIR   (reads DIR/icp_reference.csv,
       DIR/icp_corners.csv, DIR/footsteps.csv, DIR/plan_icp.json; writes DIR/plan_icp.png and
       DIR/plan_icp.svg)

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
except ImportError as exc:  # the caller reports this clearly
    sys.stderr.write("plot_icp.py: matplotlib is not available: %s\n" % exc)
    sys.exit(3)

SIDE_COLOR = {"left": "tab:blue", "right": "tab:red"}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def column(rows, name):
    return [float(r[name]) for r in rows]


def sole_corners(x, y, yaw, sole):
    c, s = math.cos(yaw), math.sin(yaw)
    local = [(sole["x_min"], sole["y_min"]), (sole["x_max"], sole["y_min"]),
             (sole["x_max"], sole["y_max"]), (sole["x_min"], sole["y_max"])]
    return [(x + c * u - s * v, y + s * u + c * v) for u, v in local]


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    out = sys.argv[1]
    meta = json.load(open(os.path.join(out, "plan_icp.json")))
    ref = read_csv(os.path.join(out, "icp_reference.csv"))
    corners = read_csv(os.path.join(out, "icp_corners.csv"))
    feet = read_csv(os.path.join(out, "footsteps.csv"))
    t = column(ref, "t")

    fig = plt.figure(figsize=(13, 6.5), constrained_layout=True)
    grid = fig.add_gridspec(2, 2, width_ratios=[1.15, 1.0])
    top = fig.add_subplot(grid[:, 0])
    ax_x = fig.add_subplot(grid[0, 1])
    ax_y = fig.add_subplot(grid[1, 1], sharex=ax_x)

    # Plan seen from above: soles rotated by yaw about the ankle.
    for f in feet:
        x, y, yaw = float(f["x"]), float(f["y"]), float(f["yaw"])
        initial = f["kind"] == "initial"
        color = SIDE_COLOR[f["side"]]
        top.add_patch(Polygon(sole_corners(x, y, yaw, meta["sole"]), closed=True,
                              facecolor="none" if initial else color,
                              alpha=1.0 if initial else 0.18, edgecolor=color,
                              linestyle="--" if initial else "-", linewidth=1.2))
        top.plot([x], [y], marker="+", color=color, markersize=6)
        if not initial:
            label = f["index"] if abs(float(f["z"])) < 1e-9 else "%s (z %.2f)" % (f["index"],
                                                                               float(f["z"]))
            top.annotate(label, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8,
                         color=color)
    top.plot(column(ref, "cmp_x"), column(ref, "cmp_y"), color="tab:green", linewidth=1.0,
             label="CMP (3.3)")
    top.plot(column(ref, "com_x"), column(ref, "com_y"), color="0.35", linestyle=":",
             linewidth=1.6, label="CoM (4.5, 4.7)")
    top.plot(column(ref, "icp_x"), column(ref, "icp_y"), color="black", linewidth=1.6,
             label="ICP reference")
    if corners:
        top.plot(column(corners, "icp_x"), column(corners, "icp_y"), linestyle="none",
                 marker="o", markersize=4, markerfacecolor="white", markeredgecolor="black",
                 label="ICP corner points")
    top.plot([], [], color=SIDE_COLOR["left"], linewidth=6, alpha=0.3, label="left sole")
    top.plot([], [], color=SIDE_COLOR["right"], linewidth=6, alpha=0.3, label="right sole")
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.grid(True, linewidth=0.3)
    top.legend(loc="best", fontsize=8)
    top.set_title("%s: %d steps, robot %s" % (os.path.basename(meta["plan"]), meta["steps"],
                                              meta["robot"]), fontsize=10)

    # Components over time; swings shaded.
    for ax, axis in ((ax_x, "x"), (ax_y, "y")):
        for f in feet:
            if f["kind"] == "step":
                ax.axvspan(float(f["t_liftoff"]), float(f["t_touchdown"]),
                           color=SIDE_COLOR[f["side"]], alpha=0.08, linewidth=0)
        ax.plot(t, column(ref, "cmp_" + axis), color="tab:green", linewidth=1.0, label="CMP")
        ax.plot(t, column(ref, "com_" + axis), color="0.35", linestyle=":", linewidth=1.6,
                label="CoM")
        ax.plot(t, column(ref, "icp_" + axis), color="black", linewidth=1.4, label="ICP")
        if corners:
            ax.plot(column(corners, "t"), column(corners, "icp_" + axis), linestyle="none",
                    marker="o", markersize=3.5, markerfacecolor="white",
                    markeredgecolor="black")
        ax.set_ylabel(axis + " [m]")
        ax.grid(True, linewidth=0.3)
    ax_x.legend(loc="best", fontsize=8)
    ax_x.set_title("omega %.3f 1/s, swings shaded (blue left, red right)" % meta["omega"],
                   fontsize=10)
    ax_y.set_xlabel("t [s]")

    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, "plan_icp." + ext), dpi=130)
    return 0


if __name__ == "__main__":
    sys.exit(main())
