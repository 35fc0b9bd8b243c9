#!/usr/bin/python3
"""Push recovery of two controllers compared with footstep_mpc.simulate().

    PYTHONPATH=build/python /usr/bin/python3 examples/python/push_recovery.py [--out build/examples]

The Atlas-like robot walks 0.3 m steps in the reduced-order simulator and is pushed forward in
the middle of its third swing (data/sims/atlas_icp_push_forward.yaml). Two ICP feedback
controllers get the same push: feedback only, and feedback with angular momentum and step
adjustment. The script prints whether each fell and draws their DCM and CMP into
OUT/push_recovery.png. With the default 700 N the feedback-only controller falls and the other
recovers by moving its next step.
"""

import argparse
import copy
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402

import footstep_mpc as fm  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SIMS = os.path.join(HERE, "..", "..", "data", "sims")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="build/examples")
    ap.add_argument("--push", type=float, default=700.0, help="push force [N] (0.1 s)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(SIMS, "atlas_icp_push_forward.yaml")) as f:
        base = yaml.safe_load(f)
    base["pushes"][0]["magnitude"] = args.push
    controllers = {
        "feedback only": {"type": "icp"},
        "angular momentum + step adjustment": base["controller"],
    }
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for label, controller in controllers.items():
        cfg = copy.deepcopy(base)
        cfg["controller"] = controller
        # A dict config: its relative robot path resolves from base_dir.
        r = fm.simulate(cfg, base_dir=SIMS)
        s, ts = r.summary, r.timeseries
        print("%-36s %s, max step adjustment %.3f m, max CMP outside support %.3f m"
              % (label, "FELL at %.2f s" % s["fall_time_s"] if s["fell"] else "recovered",
                 s["max_step_adjustment_m"], s["max_cmp_outside_support_m"]))
        axes[0].plot(ts["t"], ts["dcm_x"], label=label + " DCM x")
        axes[1].plot(ts["t"], ts["cmp_x"], label=label + " CMP x")
    axes[0].set_ylabel("DCM x [m]")
    axes[1].set_ylabel("CMP x [m]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.legend(fontsize=8)
    axes[0].set_title("%.0f N forward push for 0.1 s in the middle of the third swing" % args.push)
    fig.tight_layout()
    path = os.path.join(args.out, "push_recovery.png")
    fig.savefig(path, dpi=100)
    print("wrote", path)


if __name__ == "__main__":
    main()
