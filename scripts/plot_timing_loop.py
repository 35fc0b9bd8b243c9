#!/usr/bin/python3
"""Draws the closed-loop knee bend written by `fmpc timing --loop` (Figure 4.5 analog: walking
with the nominal and with the adjusted step timing): for every double support of each run the
knee bend the closed-loop CoM needs (the region of 4.8-4.10 from the feet where the simulator
has them), nominal timing in red, adjusted on the ICP reference in green and (MPC only) on the
MPC's own reference in blue, the touchdowns as dots, the bound as a
dashed line. One panel per plan and controller.

usage: /usr/bin/python3 scripts/plot_timing_loop.py DIR [BOUND ...]
       (reads DIR/loop.csv and DIR/loop_touchdowns.csv; writes DIR/loop.png and DIR/loop.svg;
       one BOUND per plan row, in the order the rows appear)

Needs matplotlib (Debian: python3-matplotlib, under /usr/bin/python3).
"""
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as exc:  # the caller reports this clearly
    sys.stderr.write("plot_timing_loop.py: matplotlib is not available: %s\n" % exc)
    sys.exit(3)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def split(scenario):
    """'atlas_icp_timing_0.6m_adjusted' -> ('0.6m', 'adjusted'); a timing optimized on the MPC's
    reference, 'atlas_mpc_timing_0.6m_mpc_adjusted' -> ('0.6m', 'mpc_adjusted')."""
    body = scenario.split("_timing_", 1)[-1]
    if body.endswith("_mpc_adjusted"):
        return body[: -len("_mpc_adjusted")], "mpc_adjusted"
    plan, _, kind = body.rpartition("_")
    return plan, kind


def main():
    if len(sys.argv) < 2:
        sys.stderr.write(__doc__)
        return 2
    d = sys.argv[1]
    bounds = [float(b) for b in sys.argv[2:]]
    loop = rows(os.path.join(d, "loop.csv"))
    tds = rows(os.path.join(d, "loop_touchdowns.csv"))
    plans, controllers = [], []
    for r in loop:
        p, _ = split(r["scenario"])
        if p not in plans:
            plans.append(p)
        if r["controller"] not in controllers:
            controllers.append(r["controller"])
    fig, axes = plt.subplots(len(plans), len(controllers), figsize=(6 * len(controllers),
                                                                    3.2 * len(plans)),
                             squeeze=False)
    colors = {"nominal": "tab:red", "adjusted": "tab:green", "mpc_adjusted": "tab:blue"}
    labels = {"nominal": "nominal timing", "adjusted": "adjusted (ICP reference)",
              "mpc_adjusted": "adjusted (MPC reference)"}
    for i, p in enumerate(plans):
        for j, c in enumerate(controllers):
            ax = axes[i][j]
            for kind in ("nominal", "adjusted", "mpc_adjusted"):
                pts = [r for r in loop if r["controller"] == c and split(r["scenario"]) == (p, kind)]
                if not pts:
                    continue
                # Break the line between double supports (gaps in time).
                t = [float(r["t"]) for r in pts]
                b = [float(r["knee_bend"]) for r in pts]
                seg_t, seg_b = [], []
                for k in range(len(t)):
                    if k and t[k] - t[k - 1] > 0.05:
                        ax.plot(seg_t, seg_b, color=colors[kind], lw=1.2)
                        seg_t, seg_b = [], []
                    seg_t.append(t[k])
                    seg_b.append(b[k])
                ax.plot(seg_t, seg_b, color=colors[kind], lw=1.2, label=labels[kind])
                td = [r for r in tds if r["controller"] == c and split(r["scenario"]) == (p, kind)]
                ax.plot([float(r["t"]) for r in td], [float(r["knee_bend"]) for r in td], "o",
                        color=colors[kind], mec="k", ms=5)
            if i < len(bounds):
                ax.axhline(bounds[i], color="k", ls="--", lw=1, label="bound %.2f rad" % bounds[i])
            ax.set_title("%s steps, %s controller" % (p, c), fontsize=9)
            ax.set_xlabel("t [s]")
            ax.set_ylabel("knee bend needed [rad]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    fig.suptitle("Closed-loop knee bend in double support, nominal vs adjusted timing "
                 "(Figure 4.5 analog; dots: touchdowns)", fontsize=10)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(d, "loop." + ext), dpi=130)
    return 0


if __name__ == "__main__":
    sys.exit(main())
