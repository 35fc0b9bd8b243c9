#!/usr/bin/python3
"""N-step capture margins from a `fmpc sweep` results.csv of the capturability kind
(data/sweeps/capturability_atlas.yaml): d_inf and d_1 against the minimum step time, one curve
per reach, one panel per (foot radius, CMP margin). Writes PREFIX.png and PREFIX.svg."""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_capturability.py results.csv PREFIX")
    rows = list(csv.DictReader(open(sys.argv[1], newline="")))
    if not rows:
        sys.exit("no rows")
    panels = OrderedDict()
    for r in rows:
        panels.setdefault((r["foot_radius"], r.get("cmp_margin", "0")), []).append(r)
    n = len(panels)
    cols = min(n, 2)
    nrows = (n + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(5.5 * cols, 3.8 * nrows), squeeze=False,
                             sharey=True)
    for ax, (key, prs) in zip(axes.flat, panels.items()):
        reach = OrderedDict()
        for r in prs:
            reach.setdefault(r["max_step_length"], []).append(r)
        for l, rs in reach.items():
            rs.sort(key=lambda r: float(r["min_step_time"]))
            t = [float(r["min_step_time"]) for r in rs]
            line, = ax.plot(t, [float(r["margin_inf_m"]) for r in rs], label="l_max=%s d_inf" % l)
            ax.plot(t, [float(r["margin_1_m"]) for r in rs], "--", color=line.get_color(),
                    label="l_max=%s d_1" % l)
        ax.set_title("foot radius %s m, CMP margin %s m" % key, fontsize=9)
        ax.set_xlabel("minimum step time [s]")
        ax.set_ylabel("capture margin [m]")
        ax.grid(True, lw=0.3)
    axes.flat[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[2] + ".png", dpi=120)
    fig.savefig(sys.argv[2] + ".svg")


if __name__ == "__main__":
    main()
