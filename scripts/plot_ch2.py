#!/usr/bin/python3
"""Chapter 2 figure analogs drawn from the files of `fmpc plan` and `fmpc sim` (docs/figures.md).
Each subcommand writes the CSV it draws next to the PNG and SVG (PREFIX.png, PREFIX.svg):

  omega TV_PLAN_DIR CONSTANT_PLAN_DIR PREFIX
      Figure 2.5: ω(t), CoM height and VRP height (2.12: the support height + g / (ω² − ω'))
      of one `fmpc plan` solve over a height-changing plan with ω(t) of the height plan, against
      the same solve with constant ω.
      Writes PREFIX.csv: t, omega, omega_dot, omega_constant, com_z, support_z, vrp_z,
      vrp_z_constant, dcm_x, vrp_x, dcm_x_constant, vrp_x_constant.
  overlay RUN_A RUN_B PREFIX --labels A,B [--title TEXT]
      The push pair next to Figure 2.9, and Figure 2.25: two `fmpc sim` runs in one figure (DCM
      traces and both sets of footholds seen from above, the DCM over time). Writes
      PREFIX_dcm.csv (t, then dcm_x, dcm_y,
      dcm_ref_x, dcm_ref_y per run, empty once a run has ended) and PREFIX_footholds.csv (index,
      side, nominal_x, nominal_y, then achieved x, y per run, empty when not reached).
  vrp_cmp RUN PREFIX
      Figure 2.23: the VRP the MPC asks for (mpc_vrp_*, the tracking law's output), the MPC
      solution's VRP reference, the applied CMP and CoP, and the support polygon (the hull of the
      soles in contact) over time. Writes PREFIX.csv: t, vrp, vrp_ref, cmp, cop (x, y), the
      support's bounding box, and how far each point is outside the support polygon [m].
  prediction RUN_WITH RUN_WITHOUT PREFIX
      Figure 2.24: at each MPC request, the DCM the problem starts from (2.39 predicted, or the
      stale measurement without prediction) against the DCM measured when the solution takes
      effect (the request time + the config's solve_latency, interpolated between the rows).
      Writes PREFIX.csv: run, t_request, t_apply, initial_x, initial_y, measured_x, measured_y,
      error_m.

  plan_pair FREE_PLAN_DIR FIXED_PLAN_DIR PREFIX
      Figure 2.9: one `fmpc plan` solve with the steps free against the same solve with the
      steps held on the plan (a large R_f): the planned DCM of both, overlaid, and both sets of
      footholds. Writes PREFIX_dcm.csv (t, then dcm, dcm_ref, vrp, vrp_ref x/y per plan) and
      PREFIX_footholds.csv (index, side, nominal x/y/yaw, then x, y, yaw per plan).
  reach PLAN_DIR PREFIX
      Figure 2.6: the two-circle reach lens (2.26-2.29, ERRATA 2.27) of every window step of an
      `fmpc plan` solve (plan.json "reach": the MPC's own centres, radius and stance rotation,
      the piecewise-linear (c, s) of 2.32 for a stance that is itself a window step), its
      limits, and the solved steps. Writes PREFIX_lenses.csv (one row per lens) and
      PREFIX_boundary.csv (lens, arc, x, y: points on the lens boundary, on circle `arc`).
  window PREFIX --fixed DIR,... --sliding DIR,...
      Figure 2.7: the reverse-time DCM and the VRP reference of `fmpc plan` solves with several
      initial DCM offsets (degrees of step adjustment), with the window ending after the double
      support of step m + 1 (fixed end, 2.4.7) and with a sliding window of fixed duration.
      Writes PREFIX.csv (window, run, offset, t, dcm_ref, vrp_ref, dcm x/y) and
      PREFIX_final.csv (window, run, offset, t_end, final DCM, step adjustments).

Needs matplotlib (Debian: python3-matplotlib, under /usr/bin/python3).
"""
import argparse
import csv
import json
import math
import os
import re
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon
except ImportError as exc:
    sys.stderr.write("plot_ch2.py: matplotlib is not available: %s\n" % exc)
    sys.exit(3)

GRAVITY = 9.81
REDUCED = "reduced-order point-mass simulator, not the full-body robot"


def load_json(path):
    with open(path) as f:
        return json.load(f)


def load_rows(run):
    with open(os.path.join(run, "timeseries.csv"), newline="") as f:
        return list(csv.DictReader(f))


def reached(pose):
    """A step's achieved pose, or None when the run ended before it (null entries)."""
    return pose if pose and pose[0] is not None else None


def number(text):
    return "" if text is None else repr(float(text))


def save(fig, prefix):
    fig.tight_layout()
    fig.savefig(prefix + ".png", dpi=110)
    fig.savefig(prefix + ".svg")
    plt.close(fig)


def sole_corners(x, y, yaw, sole, side):
    y_min, y_max = sole["y_min"], sole["y_max"]
    if side == "right":
        y_min, y_max = -y_max, -y_min
    c, s = math.cos(yaw), math.sin(yaw)
    local = [(sole["x_min"], y_min), (sole["x_max"], y_min), (sole["x_max"], y_max),
             (sole["x_min"], y_max)]
    return [(x + c * u - s * v, y + s * u + c * v) for u, v in local]


def convex_hull(points):
    """Andrew's monotone chain, counter-clockwise, without repeated end point."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def distance_outside(p, hull):
    """Distance from p to a counter-clockwise convex polygon (0 inside)."""
    inside = True
    best = float("inf")
    n = len(hull)
    for i in range(n):
        a, b = hull[i], hull[(i + 1) % n]
        ex, ey = b[0] - a[0], b[1] - a[1]
        if ex * (p[1] - a[1]) - ey * (p[0] - a[0]) < 0:
            inside = False
        length2 = ex * ex + ey * ey
        u = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey)
                                                   / length2))
        best = min(best, math.hypot(p[0] - a[0] - u * ex, p[1] - a[1] - u * ey))
    return 0.0 if inside else best


# ---------------------------------------------------------------------------------- omega
def cmd_omega(a):
    tv = load_json(os.path.join(a.tv, "plan.json"))
    cst = load_json(os.path.join(a.constant, "plan.json"))
    om, h = tv["omega"], tv["com_height"]
    omc = cst["omega"]
    if om["t"] != omc["t"] or om["t"] != h["t"]:
        sys.stderr.write("plot_ch2.py omega: the two plans are not sampled at the same times\n")
        return 2
    rows = []
    for k, t in enumerate(om["t"]):
        w, wd, wc = om["omega"][k], om["omega_dot"][k], omc["omega"][k]
        wdc = omc["omega_dot"][k]
        z, zs = h["z"][k], h["support_z"][k]
        # 2.12: the VRP lies g / (ω² − ω') above the CoP on the support (its height; the x-y
        # part is plan.json's). With ω(t) of 2.11 it follows the CoM height, with a constant ω
        # it stays √(g/z0)⁻² g = z0 above the support.
        rows.append([t, w, wd, wc, z, zs, zs + GRAVITY / (w * w - wd),
                     zs + GRAVITY / (wc * wc - wdc), tv["dcm"]["x"][k], tv["vrp"]["x"][k],
                     cst["dcm"]["x"][k], cst["vrp"]["x"][k]])
    names = ["t", "omega", "omega_dot", "omega_constant", "com_z", "support_z", "vrp_z",
             "vrp_z_constant", "dcm_x", "vrp_x", "dcm_x_constant", "vrp_x_constant"]
    with open(a.prefix + ".csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(names)
        for r in rows:
            w.writerow([repr(v) for v in r])
    col = {n: [r[i] for r in rows] for i, n in enumerate(names)}
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    ax[0].plot(col["t"], col["com_z"], color="tab:green", label="CoM height z(t)")
    ax[0].plot(col["t"], col["support_z"], color="0.4", drawstyle="steps-post",
               label="support height")
    ax[0].plot(col["t"], col["vrp_z"], color="tab:orange", label="VRP height, ω(t) (2.12)")
    ax[0].plot(col["t"], col["vrp_z_constant"], color="tab:orange", ls="--",
               label="VRP height, constant ω")
    ax[0].set_ylabel("height [m]")
    ax[0].legend(fontsize=8)
    ax[1].plot(col["t"], col["dcm_x"], color="tab:blue", label="DCM x, ω(t)")
    ax[1].plot(col["t"], col["vrp_x"], color="tab:orange", label="VRP x, ω(t)")
    ax[1].plot(col["t"], col["dcm_x_constant"], color="tab:blue", ls="--",
               label="DCM x, constant ω")
    ax[1].plot(col["t"], col["vrp_x_constant"], color="tab:orange", ls="--",
               label="VRP x, constant ω")
    ax[1].set_ylabel("x [m]")
    ax[1].legend(fontsize=8)
    ax[2].plot(col["t"], col["omega"], color="tab:purple", label="ω(t) of the height plan (2.11)")
    ax[2].plot(col["t"], col["omega_constant"], color="tab:purple", ls="--",
               label="constant ω = sqrt(g / z)")
    ax[2].set_ylabel("ω [1/s]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(fontsize=8)
    ax[0].set_title("Figure 2.5 analog: %s (one MPC solve, window %.2f-%.2f s)"
                    % (tv.get("title", ""), col["t"][0], col["t"][-1]), fontsize=10)
    save(fig, a.prefix)
    return 0


# -------------------------------------------------------------------------------- overlay
def cmd_overlay(a):
    labels = a.labels.split(",")
    if len(labels) != 2:
        sys.stderr.write("plot_ch2.py overlay: --labels expects two names, got %s\n" % a.labels)
        return 2
    runs = [a.run_a, a.run_b]
    series = [load_rows(r) for r in runs]
    summaries = [load_json(os.path.join(r, "summary.json")) for r in runs]
    meta = load_json(os.path.join(runs[0], "sim_meta.json"))
    keys = ["dcm_x", "dcm_y", "dcm_ref_x", "dcm_ref_y"]
    by_t = [{r["t"]: r for r in s} for s in series]
    times = [r["t"] for r in max(series, key=len)]
    with open(a.prefix + "_dcm.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t"] + ["%s_%s" % (lab, k) for lab in labels for k in keys])
        for t in times:
            row = [t]
            for m in by_t:
                row += [m[t][k] if t in m else "" for k in keys]
            w.writerow(row)
    with open(a.prefix + "_footholds.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["index", "side", "nominal_x", "nominal_y"]
                   + ["%s_%s" % (lab, k) for lab in labels for k in ("x", "y")])
        for k, step in enumerate(summaries[0]["steps"]):
            row = [step["index"], step["side"], number(step["nominal"][0]),
                   number(step["nominal"][1])]
            for s in summaries:
                ach = reached(s["steps"][k]["achieved"]) if k < len(s["steps"]) else None
                row += [number(ach[0]), number(ach[1])] if ach else ["", ""]
            w.writerow(row)

    colors = ["black", "tab:blue"]
    fig = plt.figure(figsize=(13, 9))
    grid = fig.add_gridspec(2, 2, height_ratios=[1.0, 1.0])
    top = fig.add_subplot(grid[0, :])
    sole = meta["sole"]
    for side, key in (("left", "initial_left"), ("right", "initial_right")):
        x, y, yaw = meta[key]
        top.add_patch(Polygon(sole_corners(x, y, yaw, sole, side), closed=True, fill=False,
                              ec="0.5"))
    for step in summaries[0]["steps"]:
        x, y, yaw = step["nominal"]
        top.add_patch(Polygon(sole_corners(x, y, yaw, sole, step["side"]), closed=True,
                              fill=False, ec="0.6", ls=":"))
    for lab, s, rows, c in zip(labels, summaries, series, colors):
        for step in s["steps"]:
            if reached(step["achieved"]):
                x, y, yaw = step["achieved"]
                top.add_patch(Polygon(sole_corners(x, y, yaw, sole, step["side"]), closed=True,
                                      fill=False, ec=c, lw=1.5))
        fell = " (fell at %.2f s)" % s["fall_time_s"] if s["fell"] else ""
        top.plot([float(r["dcm_x"]) for r in rows], [float(r["dcm_y"]) for r in rows], color=c,
                 label="%s: DCM, feet (max adjustment %.1f cm)%s"
                 % (lab, 100 * s["max_step_adjustment_m"], fell))
    top.plot([], [], color="0.6", ls=":", label="nominal feet")
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3)
    for i, axis in enumerate(("x", "y")):
        ax = fig.add_subplot(grid[1, i])
        for lab, rows, c in zip(labels, series, colors):
            t = [float(r["t"]) for r in rows]
            ax.plot(t, [float(r["dcm_" + axis]) for r in rows], color=c, label=lab + ": DCM")
            ax.plot(t, [float(r["dcm_ref_" + axis]) for r in rows], color=c, ls="--", lw=0.8,
                    label=lab + ": DCM reference")
        for p in meta["pushes"]:
            ax.axvspan(p["start"], p["start"] + p["duration"], color="tab:red", alpha=0.2)
        ax.set_ylabel("DCM %s [m]" % axis)
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=7)
    fig.suptitle("%s\n(%s)" % (a.title, REDUCED), fontsize=10)
    save(fig, a.prefix)
    return 0


# -------------------------------------------------------------------------------- vrp_cmp
def support_hulls(rows, meta, summary):
    """The support polygon of each row: the hull of the soles in contact (each foot's yaw from
    the plan step nearest to it, or the initial pose)."""
    sole = meta["sole"]
    poses = [(meta["initial_left"], "left"), (meta["initial_right"], "right")]
    poses += [(reached(s["achieved"]) or s["nominal"], s["side"]) for s in summary["steps"]]

    def yaw_of(x, y, side):
        best = min((p for p in poses if p[1] == side),
                   key=lambda p: math.hypot(p[0][0] - x, p[0][1] - y))
        return best[0][2]

    hulls = []
    for r in rows:
        corners = []
        for side in ("left", "right"):
            if float(r[side + "_contact"]) > 0.5:
                x, y = float(r[side + "_x"]), float(r[side + "_y"])
                corners += sole_corners(x, y, yaw_of(x, y, side), sole, side)
        hulls.append(convex_hull(corners))
    return hulls


def cmd_vrp_cmp(a):
    rows = load_rows(a.run)
    meta = load_json(os.path.join(a.run, "sim_meta.json"))
    summary = load_json(os.path.join(a.run, "summary.json"))
    if "mpc_vrp_x" not in rows[0]:
        sys.stderr.write("plot_ch2.py vrp_cmp: %s is not an MPC run (no mpc_vrp_x column)\n"
                         % a.run)
        return 2
    hulls = support_hulls(rows, meta, summary)
    # vrp: what the tracking law asks for (mpc_vrp_*); vrp_ref: the MPC solution's reference.
    points = {"vrp": "mpc_vrp_", "vrp_ref": "vrp_", "cmp": "cmp_", "cop": "cop_"}
    names = ["t"] + ["%s_%s" % (k, c) for k in points for c in "xy"]
    names += ["support_x_min", "support_x_max", "support_y_min", "support_y_max"]
    names += ["%s_outside_m" % k for k in points]
    out = []
    for r, hull in zip(rows, hulls):
        if len(hull) < 3:
            continue  # no support polygon (walking has no flight phase)
        p = {k: (float(r[v + "x"]), float(r[v + "y"])) for k, v in points.items()}
        xs, ys = [c[0] for c in hull], [c[1] for c in hull]
        out.append([float(r["t"])] + [c for k in points for c in p[k]]
                   + [min(xs), max(xs), min(ys), max(ys)]
                   + [distance_outside(p[k], hull) for k in points])
    with open(a.prefix + ".csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(names)
        for r in out:
            w.writerow([repr(v) for v in r])
    col = {n: [r[i] for r in out] for i, n in enumerate(names)}
    fig, ax = plt.subplots(3, 1, figsize=(10, 10), sharex=True)
    style = {"vrp": ("tab:orange", "-", "VRP the MPC asks for (tracking law 2.14)"),
             "vrp_ref": ("tab:orange", ":", "VRP reference of the MPC solution"),
             "cmp": ("tab:green", "-", "CMP (applied)"),
             "cop": ("tab:red", "-", "CoP (applied)")}
    for i, axis in enumerate(("x", "y")):
        ax[i].fill_between(col["t"], col["support_%s_min" % axis], col["support_%s_max" % axis],
                           color="0.85", step="post", label="support (bounding box)")
        for k, (c, ls, label) in style.items():
            ax[i].plot(col["t"], col["%s_%s" % (k, axis)], color=c, ls=ls, lw=1, label=label)
        ax[i].set_ylabel(axis + " [m]")
        ax[i].legend(fontsize=7)
    for k, (c, ls, label) in style.items():
        ax[2].plot(col["t"], [100 * v for v in col[k + "_outside_m"]], color=c, ls=ls, lw=1,
                   label=label)
    for p in meta["pushes"]:
        for x in ax:
            x.axvspan(p["start"], p["start"] + p["duration"], color="tab:red", alpha=0.15)
    ax[2].set_ylabel("outside the support [cm]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(fontsize=7)
    ax[0].set_title("Figure 2.23 analog: %s, VRP and CMP leaving the support\n(%s)"
                    % (summary["scenario"], REDUCED), fontsize=10)
    save(fig, a.prefix)
    return 0


# ----------------------------------------------------------------------------- prediction
def solve_latency(meta):
    """The MPC's solve_latency from the run's config (0.05 s, the MPC's default, if unset)."""
    try:
        with open(meta["config"]) as f:
            m = re.search(r"^\s*solve_latency:\s*([-+0-9.eE]+)", f.read(), re.M)
        return float(m.group(1)) if m else 0.05
    except OSError:
        return 0.05


def requests(run):
    """(t_request, t_apply, initial DCM, measured DCM at t_apply) of each MPC request: the rows
    where the problem's initial DCM changes (mpc_dcm_initial_* hold the last request's value)."""
    rows = load_rows(run)
    meta = load_json(os.path.join(run, "sim_meta.json"))
    latency = solve_latency(meta)
    t = [float(r["t"]) for r in rows]
    x = [float(r["dcm_x"]) for r in rows]
    y = [float(r["dcm_y"]) for r in rows]
    out = []
    prev = None
    j = 0
    for k, r in enumerate(rows):
        cur = (r["mpc_dcm_initial_x"], r["mpc_dcm_initial_y"])
        if k > 0 and cur != prev:
            # The problem's t_0 = t + Δt_s lies between rows: interpolate the measured DCM.
            ta = t[k] + latency
            while j + 1 < len(t) and t[j + 1] <= ta:
                j += 1
            if j + 1 < len(t):
                u = (ta - t[j]) / (t[j + 1] - t[j])
                out.append((t[k], ta, float(cur[0]), float(cur[1]), x[j] + u * (x[j + 1] - x[j]),
                            y[j] + u * (y[j + 1] - y[j])))
        prev = cur
    return out, rows


def cmd_prediction(a):
    runs = [("with_prediction", a.run_with), ("without_prediction", a.run_without)]
    data = {name: requests(path) for name, path in runs}
    with open(a.prefix + ".csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["run", "t_request", "t_apply", "initial_x", "initial_y", "measured_x",
                    "measured_y", "error_m"])
        for name, _ in runs:
            for tr, ta, ix, iy, mx, my in data[name][0]:
                w.writerow([name, repr(tr), repr(ta), repr(ix), repr(iy), repr(mx), repr(my),
                            repr(math.hypot(ix - mx, iy - my))])
    fig, ax = plt.subplots(3, 1, figsize=(10, 10), sharex=True)
    for i, axis in enumerate(("x", "y")):
        for (name, _), c in zip(runs, ("tab:blue", "tab:gray")):
            req, rows = data[name]
            if name == "with_prediction":
                ax[i].plot([float(r["t"]) for r in rows], [float(r["dcm_" + axis]) for r in rows],
                           color="black", lw=1, label="DCM estimate (with prediction)")
            ax[i].plot([q[1] for q in req], [q[2 + i] for q in req], ".", ms=3, color=c,
                       label="initial DCM of each problem, %s" % name.replace("_", " "))
        ax[i].set_ylabel("DCM %s [m]" % axis)
        ax[i].legend(fontsize=8)
    for (name, _), c in zip(runs, ("tab:blue", "tab:gray")):
        req = data[name][0]
        err = [math.hypot(q[2] - q[4], q[3] - q[5]) for q in req]
        rms = math.sqrt(sum(e * e for e in err) / len(err)) if err else float("nan")
        ax[2].plot([q[1] for q in req], [100 * e for e in err], ".-", ms=3, lw=0.5, color=c,
                   label="%s: RMS %.2f cm" % (name.replace("_", " "), 100 * rms))
    ax[2].set_ylabel("|initial − measured| at apply time [cm]")
    ax[2].set_xlabel("apply time t + Δt_s [s]")
    ax[2].legend(fontsize=8)
    ax[0].set_title("Figure 2.24 analog: DCM prediction (2.39) against the DCM when the plan "
                    "takes effect\n(%s)" % REDUCED, fontsize=10)
    save(fig, a.prefix)
    return 0


# ------------------------------------------------------------------------------ plan_pair
def plan_steps(plan, key):
    """Plan steps (not the initial feet) of plan.json's nominal_steps or optimized_steps."""
    return [st for st in plan[key] if st["index"] != "initial"]


def cmd_plan_pair(a):
    labels = ["free", "fixed"]
    plans = [load_json(os.path.join(d, "plan.json")) for d in (a.free, a.fixed)]
    times = plans[0]["dcm"]["t"]
    if plans[1]["dcm"]["t"] != times:
        sys.stderr.write("plot_ch2.py plan_pair: the two plans are not sampled at the same "
                         "times\n")
        return 2
    keys = ["dcm", "dcm_reference", "vrp", "vrp_reference"]
    short = {"dcm": "dcm", "dcm_reference": "dcm_ref", "vrp": "vrp", "vrp_reference": "vrp_ref"}
    with open(a.prefix + "_dcm.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t"] + ["%s_%s_%s" % (lab, short[k], c) for lab in labels for k in keys
                            for c in "xy"])
        for i, t in enumerate(times):
            w.writerow([repr(t)] + [repr(p[k][c][i]) for p in plans for k in keys for c in "xy"])
    nominal = plan_steps(plans[0], "nominal_steps")
    solved = [plan_steps(p, "optimized_steps") for p in plans]
    with open(a.prefix + "_footholds.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["index", "side", "nominal_x", "nominal_y", "nominal_yaw"]
                   + ["%s_%s" % (lab, k) for lab in labels for k in ("x", "y", "yaw")])
        for k, st in enumerate(nominal):
            w.writerow([st["index"], st["side"], repr(st["x"]), repr(st["y"]), repr(st["yaw"])]
                       + [repr(s[k][c]) for s in solved for c in ("x", "y", "yaw")])

    fig = plt.figure(figsize=(13, 9))
    grid = fig.add_gridspec(2, 2)
    top = fig.add_subplot(grid[0, :])
    sole = {"x_min": plans[0]["nominal_steps"][0]["sole"][0],
            "x_max": plans[0]["nominal_steps"][0]["sole"][1],
            "y_min": plans[0]["nominal_steps"][0]["sole"][2],
            "y_max": plans[0]["nominal_steps"][0]["sole"][3]}

    def draw_feet(steps, **kw):
        for st in steps:
            # plan.json soles are in the foot's own frame already (no mirroring by side).
            c, sn = math.cos(st["yaw"]), math.sin(st["yaw"])
            pts = [(sole["x_min"], sole["y_min"]), (sole["x_max"], sole["y_min"]),
                   (sole["x_max"], sole["y_max"]), (sole["x_min"], sole["y_max"])]
            top.add_patch(Polygon([(st["x"] + c * u - sn * v, st["y"] + sn * u + c * v)
                                   for u, v in pts], closed=True, fill=False, **kw))

    colors = {"free": "tab:blue", "fixed": "black"}
    draw_feet([st for st in plans[0]["nominal_steps"] if st["index"] == "initial"], ec="0.5")
    for lab, p, steps in zip(labels, plans, solved):
        draw_feet(steps, ec=colors[lab], lw=1.5, ls="-" if lab == "free" else "--")
        adj = max(math.hypot(s["x"] - n["x"], s["y"] - n["y"]) for s, n in zip(steps, nominal))
        top.plot(p["dcm"]["x"], p["dcm"]["y"], color=colors[lab],
                 label="steps %s: planned DCM, feet (largest step change %.1f cm)"
                 % (lab, 100 * adj))
        top.plot(p["vrp_reference"]["x"], p["vrp_reference"]["y"], color=colors[lab], ls=":",
                 lw=0.8, label="steps %s: VRP reference (2.16)" % lab)
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    for i, axis in enumerate(("x", "y")):
        ax = fig.add_subplot(grid[1, i])
        for lab, p in zip(labels, plans):
            ax.plot(times, p["dcm"][axis], color=colors[lab], label="steps %s: DCM" % lab)
            ax.plot(times, p["dcm_reference"][axis], color=colors[lab], ls="--", lw=0.8,
                    label="steps %s: reverse-time DCM reference" % lab)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("DCM %s [m]" % axis)
        ax.legend(fontsize=7)
    fig.suptitle("Figure 2.9 analog: %s, planned DCM with the steps free (R_f = %g) and fixed "
                 "(R_f = %g)" % (plans[0].get("title", ""), plans[0]["weights"]["r_f"],
                                 plans[1]["weights"]["r_f"]), fontsize=10)
    save(fig, a.prefix)
    return 0


# ---------------------------------------------------------------------------------- reach
def lens_boundary(c0, c1, r, samples):
    """Points on the boundary of the lens {|p - c0| <= r, |p - c1| <= r}: the arc of each
    circle that lies inside the other, between the circles' two intersection points."""
    d = math.hypot(c1[0] - c0[0], c1[1] - c0[1])
    half = math.acos(min(1.0, d / (2.0 * r)))  # half the angle each arc spans
    out = []
    for arc, (c, o) in enumerate(((c0, c1), (c1, c0))):
        towards = math.atan2(o[1] - c[1], o[0] - c[0])
        for k in range(samples + 1):
            ang = towards - half + 2.0 * half * k / samples
            out.append((arc, c[0] + r * math.cos(ang), c[1] + r * math.sin(ang)))
    return out


def cmd_reach(a):
    plan = load_json(os.path.join(a.plan, "plan.json"))
    lenses = plan["reach"]
    names = ["lens", "step", "side", "stance", "stance_x", "stance_y", "stance_yaw", "rotation",
             "rot_c", "rot_s", "radius", "centre0_x", "centre0_y", "centre1_x", "centre1_y",
             "x_min", "x_max", "y_min", "y_max", "step_x", "step_y", "step_outside_m"]
    with open(a.prefix + "_lenses.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(names)
        for i, L in enumerate(lenses):
            w.writerow([i, L["step"], L["side"], L["stance"], repr(L["stance_x"]),
                        repr(L["stance_y"]), repr(L["stance_yaw"]), L["rotation"],
                        repr(L["rot_c"]), repr(L["rot_s"]), repr(L["radius"]),
                        repr(L["centres"][0][0]), repr(L["centres"][0][1]),
                        repr(L["centres"][1][0]), repr(L["centres"][1][1]),
                        repr(L["limits"][0]), repr(L["limits"][1]), repr(L["limits"][2]),
                        repr(L["limits"][3]), repr(L["step_x"]), repr(L["step_y"]),
                        repr(L["step_outside_m"])])
    boundary = []
    with open(a.prefix + "_boundary.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["lens", "arc", "x", "y"])
        for i, L in enumerate(lenses):
            pts = lens_boundary(L["centres"][0], L["centres"][1], L["radius"], 90)
            boundary.append(pts)
            for arc, x, y in pts:
                w.writerow([i, arc, repr(x), repr(y)])

    fig, ax = plt.subplots(figsize=(10, 9))
    colors = ["tab:blue", "tab:red", "tab:green", "tab:purple"]
    sole = plan["nominal_steps"][0]["sole"]

    def foot(x, y, yaw, **kw):
        c, sn = math.cos(yaw), math.sin(yaw)
        pts = [(sole[0], sole[2]), (sole[1], sole[2]), (sole[1], sole[3]), (sole[0], sole[3])]
        ax.add_patch(Polygon([(x + c * u - sn * v, y + sn * u + c * v) for u, v in pts],
                             closed=True, fill=False, **kw))

    for st in plan["nominal_steps"]:
        foot(st["x"], st["y"], st["yaw"], ec="0.6", ls="--", lw=0.8)
    for i, (L, pts) in enumerate(zip(lenses, boundary)):
        col = colors[i % len(colors)]
        poly = [(x, y) for arc, x, y in pts if arc == 0] + [(x, y) for arc, x, y in pts
                                                             if arc == 1]
        ax.add_patch(Polygon(poly, closed=True, fc=col, alpha=0.18, ec=col, lw=1.2))
        c, s = L["rot_c"], L["rot_s"]
        x0, x1, y0, y1 = L["limits"]
        rect = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
        ax.plot([L["stance_x"] + c * u - s * v for u, v in rect],
                [L["stance_y"] + s * u + c * v for u, v in rect], ls=":", color=col, lw=1.2)
        for cc in L["centres"]:
            ax.add_patch(plt.Circle(cc, L["radius"], fill=False, ec=col, lw=0.4, alpha=0.4))
        ax.plot([L["stance_x"]], [L["stance_y"]], "+", color=col, ms=10)
        ax.plot([L["step_x"]], [L["step_y"]], "o", color=col, ms=6,
                label="step %s (%s) from %s (+), rotation %s (c, s) = (%.4f, %.4f): "
                      "max_i |p - p_i| - r = %.1e m" % (L["step"], L["side"], L["stance"],
                                                        L["rotation"], c, s,
                                                        L["step_outside_m"]))
    for st in plan["optimized_steps"]:
        if st["index"] in [str(L["step"]) for L in lenses]:
            foot(st["x"], st["y"], st["yaw"], ec="black", lw=1.5)
    # Frame the lenses and the feet (the full circles reach far beyond them).
    xs = [x for pts in boundary for _, x, _ in pts] + [st["x"] for st in plan["nominal_steps"]]
    ys = [y for pts in boundary for _, _, y in pts] + [st["y"] for st in plan["nominal_steps"]]
    pad = 0.15
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=1)
    ax.set_title("Figure 2.6 analog: %s\nreach lenses (shaded) of the MPC's constraint 2.38, "
                 "limits dotted, solved steps (dots, black soles), nominal soles dashed"
                 % plan.get("title", ""), fontsize=9)
    save(fig, a.prefix)
    return 0


# --------------------------------------------------------------------------------- window
def cmd_window(a):
    runs = [("fixed", d) for d in a.fixed.split(",")] + [("sliding", d) for d in
                                                         a.sliding.split(",")]
    plans = [(win, d, load_json(os.path.join(d, "plan.json"))) for win, d in runs]
    with open(a.prefix + ".csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["window", "run", "offset_x", "offset_y", "t", "dcm_ref_x", "dcm_ref_y",
                    "vrp_ref_x", "vrp_ref_y", "dcm_x", "dcm_y"])
        for win, d, p in plans:
            off = p["dcm_offset"]
            for i, t in enumerate(p["dcm"]["t"]):
                w.writerow([win, os.path.basename(d), repr(off[0]), repr(off[1]), repr(t)]
                           + [repr(p[k][c][i]) for k in ("dcm_reference", "vrp_reference", "dcm")
                              for c in "xy"])
    with open(a.prefix + "_final.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        m = max(len(p["adjustments"]) for _, _, p in plans)
        w.writerow(["window", "run", "offset_x", "offset_y", "t0", "t_end", "final_dcm_x",
                    "final_dcm_y"] + ["step%d_%s" % (i, k) for i in range(m)
                                      for k in ("index", "dx", "dy")])
        for win, d, p in plans:
            off = p["dcm_offset"]
            row = [win, os.path.basename(d), repr(off[0]), repr(off[1]), repr(p["window"]["t0"]),
                   repr(p["window"]["t_end"]), repr(p["dcm_reference"]["x"][-1]),
                   repr(p["dcm_reference"]["y"][-1])]
            for adj in p["adjustments"]:
                row += [adj["index"], repr(adj["dx"]), repr(adj["dy"])]
            w.writerow(row)

    fig, ax = plt.subplots(2, 2, figsize=(13, 9), sharex="col")
    for row, win in enumerate(("fixed", "sliding")):
        sel = [(d, p) for w_, d, p in plans if w_ == win]
        sel.sort(key=lambda q: abs(q[1]["dcm_offset"][1]) + abs(q[1]["dcm_offset"][0]))
        n = len(sel)
        for j, (d, p) in enumerate(sel):
            shade = 0.25 + 0.75 * (j / max(1, n - 1))  # darker: larger offset, more adjustment
            adj = max([math.hypot(q["dx"], q["dy"]) for q in p["adjustments"]] + [0.0])
            for col, axis in enumerate(("x", "y")):
                a_ = ax[row][col]
                t = p["dcm"]["t"]
                a_.plot(t, p["dcm_reference"][axis], color=plt.cm.Blues(shade), lw=1.3,
                        label="DCM ref., offset %.2f m, step change %.1f cm"
                        % (p["dcm_offset"][1], 100 * adj))
                a_.plot(t, p["vrp_reference"][axis], color=plt.cm.Oranges(shade), lw=0.9,
                        ls="--", label="VRP ref." if j == n - 1 else None)
                a_.plot([t[-1]], [p["dcm_reference"][axis][-1]], "o", color=plt.cm.Reds(shade),
                        ms=6, label="final DCM" if j == n - 1 else None)
        for col, axis in enumerate(("x", "y")):
            a_ = ax[row][col]
            a_.set_ylabel("%s [m]" % axis)
            a_.legend(fontsize=6)
            a_.set_title("%s window: %s" % (win, "ends after the double support of step m + 1 "
                                             "(2.4.7)" if win == "fixed" else
                                             "fixed duration from t0"), fontsize=9)
    for col in range(2):
        ax[1][col].set_xlabel("t [s]")
    fig.suptitle("Figure 2.7 analog: %s, reverse-time DCM and VRP reference for several initial "
                 "DCM offsets (darker: more step adjustment)"
                 % plans[0][2].get("title", "").split(";")[0],
                 fontsize=10)
    save(fig, a.prefix)
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("omega")
    s.add_argument("tv")
    s.add_argument("constant")
    s.add_argument("prefix")
    s = sub.add_parser("overlay")
    s.add_argument("run_a")
    s.add_argument("run_b")
    s.add_argument("prefix")
    s.add_argument("--labels", required=True)
    s.add_argument("--title", default="")
    s = sub.add_parser("vrp_cmp")
    s.add_argument("run")
    s.add_argument("prefix")
    s = sub.add_parser("prediction")
    s.add_argument("run_with")
    s.add_argument("run_without")
    s.add_argument("prefix")
    s = sub.add_parser("plan_pair")
    s.add_argument("free")
    s.add_argument("fixed")
    s.add_argument("prefix")
    s = sub.add_parser("reach")
    s.add_argument("plan")
    s.add_argument("prefix")
    s = sub.add_parser("window")
    s.add_argument("prefix")
    s.add_argument("--fixed", required=True)
    s.add_argument("--sliding", required=True)
    a = p.parse_args()
    return {"omega": cmd_omega, "overlay": cmd_overlay, "vrp_cmp": cmd_vrp_cmp,
            "prediction": cmd_prediction, "plan_pair": cmd_plan_pair, "reach": cmd_reach,
            "window": cmd_window}[a.cmd](a)


if __name__ == "__main__":
    sys.exit(main())
