#!/usr/bin/python3
"""Chapter 5 figure analogs drawn from rigid-body `fmpc sim` runs (docs/figures.md). Each
subcommand writes the CSV it draws next to the PNG and SVG (PREFIX.png, PREFIX.svg):

  knee_height STRAIGHT_RUN BENT_RUN PREFIX
      Figure 5.11: both knee angles and the CoM height over a straight-leg walk and the same walk
      with bent legs, the stance phases shaded. Writes PREFIX.csv: t, then per run (straight_,
      bent_) left_knee, right_knee, com_z, left_contact_mode, right_contact_mode (empty once a
      run has ended), and PREFIX_summary.csv: run, mean_stance_knee_angle_rad (summary.json),
      mean_stance_knee_from_rows (the rows' knees averaged over the flat-contact samples),
      com_z_min, com_z_max, toe_off_fraction.
  stairs RUN PREFIX
      Figure 5.12: the climb seen from the side (CoM, both soles, the tread outline from the
      footholds), the knee angles and the contact modes over time. Writes PREFIX.csv: t, com_x,
      com_z, left_x, left_z, right_x, right_z, left_knee, right_knee, left_contact_mode,
      right_contact_mode; and PREFIX_footholds.csv: index, side, planned_x, planned_y,
      achieved_x, achieved_y, error_m.
  push RUN PREFIX
      Push recovery on the full body: the DCM and its reference from above with the nominal and
      achieved footholds, the push force and the DCM error over time. Writes PREFIX.csv: t,
      push_x, push_y, dcm_x, dcm_y, dcm_ref_x, dcm_ref_y, dcm_error_m, base_z; and
      PREFIX_footholds.csv: index, side, nominal_x, nominal_y, achieved_x, achieved_y,
      adjustment_m.

Contact modes are the indices of wbc::ContactMode (0 none, 1 flat, 2 toe_off; docs/closed_loop.md).
Needs matplotlib (Debian: python3-matplotlib, under /usr/bin/python3).
"""
import argparse
import csv
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as exc:
    sys.stderr.write("plot_fullbody.py: matplotlib is not available: %s\n" % exc)
    sys.exit(3)

NONE, FLAT, TOE_OFF = 0, 1, 2


def load_json(path):
    with open(path) as f:
        return json.load(f)


def load_rows(run):
    path = os.path.join(run, "timeseries.csv")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit("plot_fullbody.py: %s has no rows" % path)
    for key in ("t", "com_z", "left_knee", "right_knee", "left_contact_mode"):
        if key not in rows[0]:
            sys.exit("plot_fullbody.py: %s has no column %s (not a rigid-body run?)" % (path, key))
    return rows


def num(row, key):
    v = row.get(key, "")
    return float(v) if v not in ("", None) else math.nan


def fmt(v):
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else repr(v)


def save(fig, prefix):
    fig.savefig(prefix + ".png", dpi=120)
    fig.savefig(prefix + ".svg")
    plt.close(fig)


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([fmt(v) if isinstance(v, float) else v for v in r])


def mean_stance_knee(rows):
    total, count = 0.0, 0
    for r in rows:
        for side in ("left", "right"):
            if int(num(r, side + "_contact_mode")) == FLAT:
                total += num(r, side + "_knee")
                count += 1
    return total / count if count else math.nan


def shade_stance(ax, t, modes, color):
    start = None
    for k, m in enumerate(modes + [NONE]):
        if m != NONE and start is None:
            start = k
        elif m == NONE and start is not None:
            ax.axvspan(t[start], t[min(k, len(t) - 1)], color=color, alpha=0.08, lw=0)
            start = None


def knee_height(args):
    runs = [("straight", args.straight), ("bent", args.bent)]
    data = {name: load_rows(d) for name, d in runs}
    n = max(len(r) for r in data.values())
    cols = ["left_knee", "right_knee", "com_z", "left_contact_mode", "right_contact_mode"]
    header = ["t"] + ["%s_%s" % (name, c) for name, _ in runs for c in cols]
    longest = max(data.values(), key=len)
    out = []
    for k in range(n):
        row = [num(longest[k], "t")]
        for name, _ in runs:
            r = data[name]
            row += [num(r[k], c) if k < len(r) else math.nan for c in cols]
        out.append(row)
    write_csv(args.prefix + ".csv", header, out)
    summary = []
    for name, d in runs:
        rows = data[name]
        s = load_json(os.path.join(d, "summary.json"))
        z = [num(r, "com_z") for r in rows]
        summary.append([name, s["wbc"]["mean_stance_knee_angle_rad"], mean_stance_knee(rows),
                        min(z), max(z), s["wbc"]["toe_off_fraction"]])
    write_csv(args.prefix + "_summary.csv",
              ["run", "mean_stance_knee_angle_rad", "mean_stance_knee_from_rows", "com_z_min",
               "com_z_max", "toe_off_fraction"], summary)

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    colors = {"straight": "tab:blue", "bent": "tab:orange"}
    for name, _ in runs:
        rows = data[name]
        t = [num(r, "t") for r in rows]
        for ax, side in zip(axes[:2], ("left", "right")):
            ax.plot(t, [num(r, side + "_knee") for r in rows], color=colors[name], label=name)
        axes[2].plot(t, [num(r, "com_z") for r in rows], color=colors[name], label=name)
    t0 = [num(r, "t") for r in data["straight"]]
    for ax, side in zip(axes[:2], ("left", "right")):
        shade_stance(ax, t0, [int(num(r, side + "_contact_mode")) for r in data["straight"]],
                     "tab:blue")
        ax.set_ylabel("%s knee [rad]" % side)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[2].set_ylabel("CoM height [m]")
    axes[2].set_xlabel("t [s]")
    axes[2].grid(alpha=0.3)
    axes[0].set_title("Figure 5.11 analog: knee angles and CoM height, straight vs bent legs\n"
                      "(rigid-body Atlas-like robot; shading: straight run's stance)")
    fig.tight_layout()
    save(fig, args.prefix)


def footholds(run, planned_key):
    s = load_json(os.path.join(run, "summary.json"))
    out = []
    for st in s["steps"]:
        p, a = st[planned_key], st["achieved"]
        ok = all(v is not None for v in p[:2] + a[:2])
        err = math.hypot(a[0] - p[0], a[1] - p[1]) if ok else math.nan
        out.append([st["index"], st["side"], p[0], p[1], a[0] if ok else math.nan,
                    a[1] if ok else math.nan, err])
    return out


def stairs(args):
    rows = load_rows(args.run)
    cols = ["t", "com_x", "com_z", "left_x", "left_z", "right_x", "right_z", "left_knee",
            "right_knee", "left_contact_mode", "right_contact_mode"]
    write_csv(args.prefix + ".csv", cols, [[num(r, c) for c in cols] for r in rows])
    fh = footholds(args.run, "planned")
    write_csv(args.prefix + "_footholds.csv",
              ["index", "side", "planned_x", "planned_y", "achieved_x", "achieved_y", "error_m"],
              fh)
    s = load_json(os.path.join(args.run, "summary.json"))
    fig, (side, knees) = plt.subplots(2, 1, figsize=(9, 8),
                                      gridspec_kw={"height_ratios": [3, 2]})
    side.plot([num(r, "com_x") for r in rows], [num(r, "com_z") for r in rows], "k-",
              label="CoM")
    for name, color in (("left", "tab:red"), ("right", "tab:blue")):
        side.plot([num(r, name + "_x") for r in rows], [num(r, name + "_z") for r in rows],
                  color=color, lw=0.8, label=name + " sole")
    side.set_xlabel("x [m]")
    side.set_ylabel("z [m]")
    side.set_aspect("equal", adjustable="datalim")
    side.grid(alpha=0.3)
    side.legend(loc="upper left")
    side.set_title("Figure 5.12 analog: %s, max foothold error %.1f mm\n(rigid-body "
                   "Atlas-like robot under the full stack)"
                   % (s.get("scenario", ""), 1e3 * s["wbc"]["max_foothold_error_m"]))
    t = [num(r, "t") for r in rows]
    for name, color in (("left", "tab:red"), ("right", "tab:blue")):
        knees.plot(t, [num(r, name + "_knee") for r in rows], color=color, label=name + " knee")
        shade_stance(knees, t, [int(num(r, name + "_contact_mode")) for r in rows], color)
    knees.set_xlabel("t [s]")
    knees.set_ylabel("knee [rad]")
    knees.grid(alpha=0.3)
    knees.legend(loc="upper right")
    fig.tight_layout()
    save(fig, args.prefix)


def push(args):
    rows = load_rows(args.run)
    out = []
    for r in rows:
        e = math.hypot(num(r, "dcm_x") - num(r, "dcm_ref_x"), num(r, "dcm_y") - num(r, "dcm_ref_y"))
        out.append([num(r, c) for c in ("t", "push_x", "push_y", "dcm_x", "dcm_y", "dcm_ref_x",
                                         "dcm_ref_y")] + [e, num(r, "base_z")])
    write_csv(args.prefix + ".csv", ["t", "push_x", "push_y", "dcm_x", "dcm_y", "dcm_ref_x",
                                     "dcm_ref_y", "dcm_error_m", "base_z"], out)
    fh = footholds(args.run, "nominal")
    write_csv(args.prefix + "_footholds.csv",
              ["index", "side", "nominal_x", "nominal_y", "achieved_x", "achieved_y",
               "adjustment_m"], fh)
    s = load_json(os.path.join(args.run, "summary.json"))
    fig, (top, force) = plt.subplots(2, 1, figsize=(9, 8), gridspec_kw={"height_ratios": [3, 2]})
    top.plot([r[3] for r in out], [r[4] for r in out], "k-", label="DCM")
    top.plot([r[5] for r in out], [r[6] for r in out], "k--", lw=0.8, label="DCM reference")
    top.plot([f[2] for f in fh], [f[3] for f in fh], "o", mfc="none", color="0.5",
             label="nominal footholds")
    top.plot([f[4] for f in fh], [f[5] for f in fh], "x", color="tab:red",
             label="achieved footholds")
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.grid(alpha=0.3)
    top.legend(loc="best", fontsize=8)
    top.set_title("Push recovery on the full body: %s, fell %s, max step adjustment %.1f cm"
                  % (s.get("scenario", ""), s["fell"], 100 * s["max_step_adjustment_m"]))
    t = [r[0] for r in out]
    force.plot(t, [math.hypot(r[1], r[2]) for r in out], color="tab:purple", label="|push| [N]")
    force.set_ylabel("push [N]")
    force.set_xlabel("t [s]")
    ax2 = force.twinx()
    ax2.plot(t, [r[7] for r in out], color="k", lw=0.8, label="DCM error")
    ax2.set_ylabel("DCM error [m]")
    force.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, args.prefix)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    k = sub.add_parser("knee_height")
    k.add_argument("straight")
    k.add_argument("bent")
    k.add_argument("prefix")
    s = sub.add_parser("stairs")
    s.add_argument("run")
    s.add_argument("prefix")
    u = sub.add_parser("push")
    u.add_argument("run")
    u.add_argument("prefix")
    a = p.parse_args()
    {"knee_height": knee_height, "stairs": stairs, "push": push}[a.cmd](a)


if __name__ == "__main__":
    main()
