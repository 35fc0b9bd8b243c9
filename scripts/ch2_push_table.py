#!/usr/bin/python3
"""The chapter 2 push table (docs/figures.md, "Chapter 2 push table"): the three pushes of the
dissertation's Figures 2.19-2.21 with both ω modes and with and without the CMP margin, and the
cinder-block walk with both ω modes, each an `fmpc sim` run of a shipped config with the
controller keys `omega` and `cmp_margin` appended. Reduced-order simulator.

usage: /usr/bin/python3 scripts/ch2_push_table.py [--fmpc build/bin/fmpc] --out DIR

Writes DIR/ch2_push_table.md (also printed), DIR/ch2_push_table.json and DIR/runs/NAME/ (the
configs and the runs' files). Largest adjustment = summary.json's max_step_adjustment_m (the
largest |achieved - nominal| over the steps), with that step's dx, dy; tracking error = |DCM -
DCM reference| over timeseries.csv.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(os.path.dirname(HERE), "data")

PUSHES = [  # config, label, the dissertation's largest adjustment [cm]
    ("escher_mpc_push_lateral_210n", "lateral 210 N (Fig. 2.19)", 14.0),
    ("escher_mpc_push_lateral_180n_forward_220n", "180 N lateral + 220 N forward (Fig. 2.20)", 16.2),
    ("escher_mpc_push_forward_270n", "forward 270 N (Fig. 2.21)", 24.6),
]
OMEGA = ["constant", "time_varying"]
MARGINS = [("0", "0"), ("robot", "0.10 m")]


def variant(config, name, keys, out):
    """The shipped config with an absolute robot path and `keys` appended to its controller
    mapping (the shipped MPC configs end with it)."""
    with open(os.path.join(DATA, "sims", config + ".yaml")) as f:
        text = f.read()
    text = text.replace("robot: ../robots/", "robot: %s/robots/" % DATA)
    for key in keys:
        if "\n  %s:" % key in text:
            sys.exit("ch2_push_table.py: %s already sets %s" % (config, key))
    if not text.endswith("\n"):
        text += "\n"
    text += "".join("  %s: %s\n" % (k, v) for k, v in keys.items())
    run = os.path.join(out, "runs", name)
    os.makedirs(run, exist_ok=True)
    path = os.path.join(run, "config.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path, run


def simulate(fmpc, config, name, keys, out):
    path, run = variant(config, name, keys, out)
    r = subprocess.run([fmpc, "sim", path, "--out", run, "--no-plot"], capture_output=True,
                       text=True)
    if r.returncode != 0:
        sys.exit("ch2_push_table.py: fmpc sim %s failed (%d):\n%s" % (path, r.returncode,
                                                                       r.stderr))
    with open(os.path.join(run, "summary.json")) as f:
        s = json.load(f)
    best = (0.0, 0.0, 0.0)
    for step in s["steps"]:
        a, n = step["achieved"], step["nominal"]
        if a[0] is None:
            continue
        d = math.hypot(a[0] - n[0], a[1] - n[1])
        if d > best[0]:
            best = (d, a[0] - n[0], a[1] - n[1])
    return run, {"config": path, "fell": s["fell"], "omega_mode": s.get("omega_mode"),
                 "max_step_adjustment_m": s["max_step_adjustment_m"],
                 "largest_step_dx_m": best[1], "largest_step_dy_m": best[2],
                 "max_cmp_outside_support_m": s["max_cmp_outside_support_m"],
                 "solves": s["solves"], "failed_solves": s["failed_solves"]}


def tracking_error(run):
    with open(os.path.join(run, "timeseries.csv"), newline="") as f:
        e = [math.hypot(float(r["dcm_x"]) - float(r["dcm_ref_x"]),
                        float(r["dcm_y"]) - float(r["dcm_ref_y"])) for r in csv.DictReader(f)]
    return max(e), math.sqrt(sum(v * v for v in e) / len(e))


def cm(v):
    return "%.1f" % (100 * v)


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmpc", default=os.path.join(os.path.dirname(HERE), "build", "bin", "fmpc"))
    p.add_argument("--out", required=True)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    result = {"pushes": [], "cinder_blocks": []}
    md = ["# Chapter 2 pushes and the cinder blocks (reduced-order simulator)", "",
          "Made by `scripts/ch2_push_table.py --out %s`. Largest step adjustment in cm (that "
          "step's dx, dy), CMP = max_cmp_outside_support_m; every run as its shipped config "
          "with `omega` and `cmp_margin` set." % a.out, "",
          "| push | ω | cmp_margin 0 | cmp_margin robot (0.10 m) | dissertation |",
          "|---|---|---|---|---|"]
    for config, label, diss in PUSHES:
        for omega in OMEGA:
            cells = []
            for margin, margin_label in MARGINS:
                name = "%s_%s_cmp_%s" % (config, omega, margin)
                _, r = simulate(a.fmpc, config, name, {"omega": omega, "cmp_margin": margin},
                                a.out)
                r.update({"push": label, "omega": omega, "cmp_margin": margin_label,
                          "dissertation_cm": diss})
                result["pushes"].append(r)
                cells.append("%s cm (%+.1f, %+.1f), CMP %s cm%s" % (
                    cm(r["max_step_adjustment_m"]), 100 * r["largest_step_dx_m"],
                    100 * r["largest_step_dy_m"], cm(r["max_cmp_outside_support_m"]),
                    ", **fell**" if r["fell"] else ""))
            md.append("| %s | %s | %s | %s | %.1f cm |" % (label, omega, cells[0], cells[1], diss))
    md += ["", "Cinder blocks (`escher_mpc_cinder_blocks`, R_f = 100, each step on its block), "
           "DCM tracking error |ξ − ξ_ref| over the run:", "",
           "| ω | largest step adjustment | tracking error max / RMS | CMP outside | fell |",
           "|---|---|---|---|---|"]
    for omega in OMEGA:
        run, r = simulate(a.fmpc, "escher_mpc_cinder_blocks", "cinder_blocks_%s" % omega,
                          {"omega": omega}, a.out)
        emax, erms = tracking_error(run)
        r.update({"omega": omega, "tracking_error_max_m": emax, "tracking_error_rms_m": erms})
        result["cinder_blocks"].append(r)
        md.append("| %s | %s cm | %.2f / %.2f cm | %s cm | %s |" % (
            omega, cm(r["max_step_adjustment_m"]), 100 * emax, 100 * erms,
            cm(r["max_cmp_outside_support_m"]), "yes" if r["fell"] else "no"))
    text = "\n".join(md) + "\n"
    with open(os.path.join(a.out, "ch2_push_table.md"), "w") as f:
        f.write(text)
    with open(os.path.join(a.out, "ch2_push_table.json"), "w") as f:
        json.dump(result, f, indent=2)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
