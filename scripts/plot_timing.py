#!/usr/bin/python3
"""Draws the output of `fmpc timing` like the dissertation's Figure 4.7: for each plan (one
panel per step length) the current transfer, current swing and upcoming transfer durations
chosen by the QP loop against the maximum knee bend allowed at touchdown, with NLopt's
durations as markers and the knee bend the original timing needs as a dotted line.

usage: /usr/bin/python3 scripts/plot_timing.py DIR   (reads DIR/timing.csv, DIR/timing.json;
       writes DIR/timing.png and DIR/timing.svg)

Needs matplotlib (Debian: python3-matplotlib, under /usr/bin/python3).
"""
import csv
import json
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as exc:  # the caller reports this clearly
    sys.stderr.write("plot_timing.py: matplotlib is not available: %s\n" % exc)
    sys.exit(3)

SERIES = [
    ("transfer", "current transfer", "tab:blue", ("nlopt_T_iniDS", "nlopt_T_endDS")),
    ("swing", "current swing", "tab:orange", ("nlopt_T_iniSS", "nlopt_T_endSS")),
    ("next_transfer", "upcoming transfer", "tab:green",
     ("nlopt_T_iniDS_next", "nlopt_T_endDS_next")),
]


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    d = sys.argv[1]
    with open(os.path.join(d, "timing.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(d, "timing.json")) as f:
        meta = json.load(f)
    # One panel per (plan, step); rows of a panel sorted by the bound.
    panels = {}
    for r in rows:
        panels.setdefault((r["plan"], int(r["step"])), []).append(r)
    keys = sorted(panels, key=lambda k: (float(panels[k][0]["step_length"]), k[1]))
    fig, axes = plt.subplots(len(keys), 1, figsize=(7.0, 2.6 * len(keys) + 0.6), squeeze=False)
    for ax, key in zip(axes[:, 0], keys):
        pr = sorted(panels[key], key=lambda r: float(r["max_knee_bend"]))
        x = [float(r["max_knee_bend"]) for r in pr]
        for col, label, color, nl in SERIES:
            y = [float(r[col]) for r in pr]
            ax.plot(x, y, "-", color=color, label=label + " (QP loop)")
            yn = [float(r[nl[0]]) + float(r[nl[1]]) for r in pr]
            ax.plot(x, yn, "x", color=color, ms=5, label=label + " (NLopt)")
        bend0 = float(pr[0]["initial_knee_bend"])
        if bend0 <= max(x) * 1.05:
            ax.axvline(bend0, color="gray", ls=":", lw=1)
        missed = [float(r["max_knee_bend"]) for r in pr if r["status"] == "max_iterations"]
        for m in missed:
            ax.axvspan(m - 0.01, m + 0.01, color="red", alpha=0.15, lw=0)
        step_txt = "" if len(set(k[1] for k in keys)) == 1 else ", touchdown %d" % key[1]
        ax.set_title("%.2g m steps%s: original timing needs %.2f rad"
                     % (float(pr[0]["step_length"]), step_txt, bend0), fontsize=10)
        ax.set_ylabel("duration [s]")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("maximum knee bend at touchdown [rad]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.suptitle("Step timing for a maximum knee bend (%s, %s)"
                 % (meta.get("robot", ""), "QP loop vs. NLopt"), fontsize=11)
    fig.tight_layout(rect=(0, 0.08, 1, 0.97))
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(d, "timing." + ext), dpi=130)
    return 0


if __name__ == "__main__":
    sys.exit(main())
