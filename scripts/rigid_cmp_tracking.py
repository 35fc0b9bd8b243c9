#!/usr/bin/python3
"""How well a rigid-body run realized the CMP its whole-body controller was given
(docs/closed_loop.md, "The MPC on the full body").

usage: /usr/bin/python3 scripts/rigid_cmp_tracking.py RUN_DIR [RUN_DIR ...] [--window 3]

For each `fmpc sim` output folder of a rigid-body walk, the realized CMP is the one of the ICP
dynamics the controller commands (5.2, c'' = w^2 (c - r_cmp)) solved for r_cmp with the CoM
acceleration of the run itself: r = c - c''/w^2, c'' the central difference of the
timeseries' com_vx, com_vy over +-WINDOW rows (one row per walking-controller tick, 4 ms), w^2
= g / z with z the first row's CoM height above the ground the soles stand on. Rows with a push
acting within the window are left out (the push's force moves the CoM too). Printed per phase
(single or double support, from the contact flags): RMS, 95th percentile and maximum of
|r - r_cmd| with r_cmd the cmp_x, cmp_y columns, and the share of rows more than 2 cm off.
On a reduced-order run, where the simulator applies the CMP exactly, this reads a few mm (the
finite difference's own error). The timeseries' cmp_force_x/y (the CMP of the sensed ground force) would do as well were its
horizontal part not chattering with the regularized friction.
"""
import argparse
import csv
import math
import os
import sys

G = 9.81


def column(rows, name):
    return [float(r[name]) if r[name] not in ("", "nan") else math.nan for r in rows]


def percentile(values, p):
    v = sorted(values)
    return v[min(len(v) - 1, int(p * len(v)))] if v else math.nan


def analyse(run, window):
    path = os.path.join(run, "timeseries.csv")
    if not os.path.isfile(path):
        sys.exit("rigid_cmp_tracking.py: expected an fmpc sim output folder, got %s (no "
                 "timeseries.csv)" % run)
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if len(rows) < 2 * window + 2:
        sys.exit("rigid_cmp_tracking.py: %s has too few rows" % path)
    for name in ("com_vx", "push_x", "left_contact", "left_z"):
        if name not in rows[0]:
            sys.exit("rigid_cmp_tracking.py: %s has no %s column (a rigid-body walk?)" % (path, name))
    t = column(rows, "t")
    cx, cy, cz = column(rows, "com_x"), column(rows, "com_y"), column(rows, "com_z")
    vx, vy = column(rows, "com_vx"), column(rows, "com_vy")
    rx, ry = column(rows, "cmp_x"), column(rows, "cmp_y")
    px, py = column(rows, "push_x"), column(rows, "push_y")
    lc, rc = column(rows, "left_contact"), column(rows, "right_contact")
    ground = 0.5 * (column(rows, "left_z")[0] + column(rows, "right_z")[0])
    w2 = G / (cz[0] - ground)
    phases = {"single support": [], "double support": []}
    for i in range(window, len(rows) - window):
        if any(px[j] != 0.0 or py[j] != 0.0 for j in range(i - window, i + window + 1)):
            continue
        dt = t[i + window] - t[i - window]
        ax = (vx[i + window] - vx[i - window]) / dt
        ay = (vy[i + window] - vy[i - window]) / dt
        ex = cx[i] - ax / w2 - rx[i]
        ey = cy[i] - ay / w2 - ry[i]
        if math.isnan(ex) or math.isnan(ey):
            continue
        contacts = int(lc[i] > 0.5) + int(rc[i] > 0.5)
        if contacts == 0:
            continue
        phases["single support" if contacts == 1 else "double support"].append(math.hypot(ex, ey))
    print("%s (w^2 = %.3f 1/s^2):" % (run, w2))
    for name, err in phases.items():
        if not err:
            print("  %s: no rows" % name)
            continue
        rms = math.sqrt(sum(e * e for e in err) / len(err))
        off = sum(1 for e in err if e > 0.02) / len(err)
        print("  %s: %d rows, |realized - commanded CMP| RMS %.1f mm, p95 %.1f mm, max %.1f mm, "
              "%.1f%% of rows > 2 cm" % (name, len(err), 1e3 * rms, 1e3 * percentile(err, 0.95),
                                         1e3 * max(err), 100.0 * off))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="fmpc sim output folders of rigid-body walks")
    ap.add_argument("--window", type=int, default=3,
                    help="half-width of the central difference, in rows (default 3)")
    a = ap.parse_args()
    if a.window < 1:
        sys.exit("rigid_cmp_tracking.py: --window: expected >= 1, got %d" % a.window)
    for run in a.runs:
        analyse(run, a.window)


if __name__ == "__main__":
    main()
