#!/usr/bin/python3
"""Polar plots of maximum recoverable pushes from a `fmpc sweep` results.csv (Figures 3.8-3.11
analogs): one panel per combination of the --panels columns, one closed curve per value of the
--series column, radius = --radius column (divided by --scale), angle = --angle column [deg].
Several CSVs may be given (e.g. one sweep per simulator): each row then also has a `source`
column, the name of its file's folder, for --panels or --series.
Writes PREFIX.png and PREFIX.svg. Needs python3-matplotlib (run with /usr/bin/python3)."""
import argparse
import csv
import math
import os
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv", nargs="+")
    ap.add_argument("prefix")
    ap.add_argument("--angle", default="push.direction_deg")
    ap.add_argument("--radius", default="max_push_n")
    ap.add_argument("--series", default="variant")
    ap.add_argument("--panels", default="speed,plan.step_length")
    ap.add_argument("--scale", type=float, default=1.0, help="divide the radius by this")
    ap.add_argument("--unit", default="N")
    ap.add_argument("--bound", default="",
                    help="column drawn dashed per series (e.g. capture_bound_push_n)")
    ap.add_argument("--title", default="")
    a = ap.parse_args()

    rows = []
    for path in a.csv:
        with open(path, newline="") as f:
            part = list(csv.DictReader(f))
        if not part:
            sys.exit("no rows in " + path)
        source = os.path.basename(os.path.dirname(os.path.abspath(path)))
        for r in part:
            r["source"] = source
        rows += part
    names = ", ".join(a.csv)
    panel_keys = [k for k in a.panels.split(",") if k]
    for k in panel_keys + [a.angle, a.radius, a.series]:
        if k not in rows[0]:
            sys.exit("column '%s' not in %s" % (k, names))
    panels = OrderedDict()
    for r in rows:
        panels.setdefault(tuple(r[k] for k in panel_keys), []).append(r)
    def num(v):
        try:
            return float(v)
        except ValueError:
            return float("nan")

    # One radial scale for every panel, so that panels compare.
    rmax = max([num(r[a.radius]) for r in rows if not math.isnan(num(r[a.radius]))] +
               ([num(r[a.bound]) for r in rows if not math.isnan(num(r[a.bound]))]
                if a.bound and a.bound in rows[0] else []) +
               [1e-9]) / a.scale * 1.05
    n = len(panels)
    cols = min(n, 2)
    nrows = (n + cols - 1) // cols
    fig = plt.figure(figsize=(5.2 * cols, 4.8 * nrows))
    for i, (key, prs) in enumerate(panels.items()):
        ax = fig.add_subplot(nrows, cols, i + 1, projection="polar")
        series = OrderedDict()
        for r in prs:
            series.setdefault(r[a.series], []).append(r)
        for name, srs in series.items():
            pts = sorted((float(r[a.angle]), r[a.radius]) for r in srs)
            th = [math.radians(p[0]) for p in pts]
            rad = [num(p[1]) / a.scale for p in pts]  # an empty cell (error row) is a gap
            line, = ax.plot(th + th[:1], rad + rad[:1], marker="o", ms=3, label=name)
            if a.bound and a.bound in srs[0]:
                # The series' own bound (it depends on the variant's limits), dashed in its
                # colour; an empty cell is a gap.
                pts = sorted((float(r[a.angle]), num(r[a.bound])) for r in srs)
                bth = [math.radians(p[0]) for p in pts]
                brad = [p[1] / a.scale for p in pts]
                ax.plot(bth + bth[:1], brad + brad[:1], "--", lw=0.8, color=line.get_color(),
                        label=name + " bound")
        ax.set_rmax(rmax)
        ax.set_title(", ".join("%s=%s" % kv for kv in zip(panel_keys, key)), fontsize=9)
        ax.tick_params(labelsize=7)
    # One legend entry per label across panels.
    seen = OrderedDict()
    for ax in fig.axes:
        for h, l in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(l, h)
    fig.legend(list(seen.values()), list(seen.keys()), loc="lower center",
               ncol=min(4, len(seen)), fontsize=8)
    fig.suptitle((a.title + " " if a.title else "") + "(radius: %s [%s])" % (a.radius, a.unit),
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    fig.savefig(a.prefix + ".png", dpi=120)
    fig.savefig(a.prefix + ".svg")


if __name__ == "__main__":
    main()
