#!/usr/bin/python3
"""A footstep MPC plan drawn with matplotlib from footstep_mpc.plan().

    PYTHONPATH=build/python /usr/bin/python3 examples/python/plan_figure.py \
        [--config data/mpc/plan_2.yaml] [--out build/examples]

Draws the nominal (dashed) and optimized (solid) footprints, the DCM, VRP and CoM of the MPC
solution, and the DCM against time, into OUT/plan_figure.png.
"""

import argparse
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

import footstep_mpc as fm  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def sole(step):
    x0, x1, y0, y1 = step["sole"]
    c, s = math.cos(step["yaw"]), math.sin(step["yaw"])
    return [(step["x"] + c * a - s * b, step["y"] + s * a + c * b) for a, b in [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=os.path.join(HERE, "..", "..", "data", "mpc", "plan_2.yaml"))
    ap.add_argument("--out", default="build/examples")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    r = fm.plan(args.config)
    p, ts = r.plan, r.timeseries
    print("%s: %s, %d nodes, gap %.1e" % (p["title"], r.status, p["solver"]["nodes"], p["solver"]["gap"]))
    for a in p["adjustments"]:
        print("  step %d moved by (%.3f, %.3f) m, yaw %.3f rad" % (a["index"], a["dx"], a["dy"], a["dyaw"]))

    fig, (ax, axt) = plt.subplots(1, 2, figsize=(12, 5))
    for steps, style in [(p["nominal_steps"], "--"), (p["optimized_steps"], "-")]:
        for s in steps:
            ax.add_patch(Polygon(sole(s), closed=True, fill=False, ls=style,
                                 ec="tab:blue" if s["side"] == "left" else "tab:red"))
    ax.plot(ts["dcm_x"], ts["dcm_y"], label="DCM")
    ax.plot(ts["vrp_x"], ts["vrp_y"], label="VRP")
    ax.plot(ts["com_x"], ts["com_y"], label="CoM")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend()
    ax.set_title(p["title"])
    axt.plot(ts["t"], ts["dcm_x"], label="DCM x")
    axt.plot(ts["t"], ts["dcm_y"], label="DCM y")
    axt.plot(ts["t"], ts["dcm_reference_x"], ":", label="DCM reference x")
    axt.set_xlabel("t [s]")
    axt.legend()
    fig.tight_layout()
    path = os.path.join(args.out, "plan_figure.png")
    fig.savefig(path, dpi=100)
    print("wrote", path)


if __name__ == "__main__":
    main()
