#!/usr/bin/python3
"""Draws the chapter 4 feasibility geometry written by `fmpc timing --geometry` (Figures 4.3 and
4.4 analogs) for selected touchdowns: flat ground, a stair up and a stair down.

  sections: the vertical section along the feet through the adjusted CoM (CoM space: the
            spheres of 4.8 moved by the hip offsets, cut by that plane): circles of radius l_min
            and l_max about each ankle at its own height, the hip heights where both legs are within [l_min, l_max] shaded, and the
            hip at the touchdown CoM before (red) and after (green) the timing adjustment.
  regions:  the x-y CoM region of 4.9-4.10 (straight edges on flat ground, arcs on a stair),
            the circles of radius l_max about the sphere centres, and the touchdown CoM before
            and after, with the required adjustment along the axis.

usage: /usr/bin/python3 scripts/plot_timing_geometry.py sections|regions DIR BOUND
       [PLAN_STEM:STEP[:BOUND] ...]   (reads DIR/sections.csv or DIR/regions.csv and DIR/touchdowns.csv;
       writes DIR/sections.png/.svg or DIR/regions.png/.svg). BOUND selects the max_knee_bend
       rows (a panel may name its own); each PLAN_STEM:STEP one panel (default: the first touchdown of every plan).

Needs matplotlib (Debian: python3-matplotlib, under /usr/bin/python3).
"""
import csv
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as exc:  # the caller reports this clearly
    sys.stderr.write("plot_timing_geometry.py: matplotlib is not available: %s\n" % exc)
    sys.exit(3)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def stem(plan):
    return os.path.splitext(os.path.basename(plan))[0]


def circle(ax, cx, cy, r, **kw):
    t = [2 * math.pi * k / 200 for k in range(201)]
    ax.plot([cx + r * math.cos(a) for a in t], [cy + r * math.sin(a) for a in t], **kw)


def title(td):
    rise = float(td["lead_z"]) - float(td["trail_z"])
    ground = "flat" if abs(rise) < 1e-9 else ("stair up %.2f m" % rise if rise > 0 else
                                               "stair down %.2f m" % -rise)
    return "%s, touchdown %s (%s), bound %s rad\nknee bend %.2f -> %.2f rad (%s)" % (
        stem(td["plan"]), td["step"], ground, td["max_knee_bend"], float(td["initial_knee_bend"]),
        float(td["knee_bend"]), td["status"])


def sections(ax, sec, td):
    v = float(td["v"])
    D = float(td["distance"])
    lmin = math.sqrt(max(0.0, float(td["min_length"]) ** 2 - v * v))
    lmax = math.sqrt(float(td["max_length"]) ** 2 - v * v)
    zt, zl = float(td["trail_z"]), float(td["lead_z"])
    for (u, z, name) in ((-D / 2, zt, "trailing"), (D / 2, zl, "leading")):
        circle(ax, u, z, lmax, color="tab:olive", lw=1, ls="-")
        circle(ax, u, z, lmin, color="darkgreen", lw=1, ls="--")
        ax.plot([u], [z], "o", color="tab:blue", ms=7)
        ax.annotate(name + " ankle", (u, z), textcoords="offset points", xytext=(4, -12),
                    fontsize=7)
    us = [float(r["u"]) for r in sec]
    ax.fill_between(us, [float(r["hip_low"]) for r in sec], [float(r["hip_high"]) for r in sec],
                    color="tab:green", alpha=0.35, lw=0, label="hips within the bound")
    for key, color, lab in (("0", "tab:red", "nominal timing"), ("", "tab:green", "adjusted")):
        u, h = float(td["u" + key]), float(td["hip" + key])
        if math.isfinite(h):
            ax.plot([u], [h], "o", color=color, ms=8, mec="k", label="hip, " + lab)
            for (a, z) in ((-D / 2, zt), (D / 2, zl)):
                ax.plot([a, u], [z, h], color=color, lw=1)
    ax.set_xlabel("along the feet from their midpoint [m]")
    ax.set_ylabel("height [m]")
    ax.set_aspect("equal")
    ax.set_ylim(min(zt, zl) - 0.1, max(zt, zl) + lmax + 0.1)


def regions(ax, reg, td):
    lmax = float(td["max_length"])
    for (x, y, name) in ((td["trail_x"], td["trail_y"], "s trail"),
                         (td["lead_x"], td["lead_y"], "s lead")):
        x, y = float(x), float(y)
        circle(ax, x, y, lmax, color="tab:blue", lw=1)
        ax.plot([x], [y], "o", color="tab:blue")
        ax.annotate(name, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.plot([float(td["trail_x"]), float(td["lead_x"])], [float(td["trail_y"]),
                                                          float(td["lead_y"])], color="tab:red",
            lw=1, label="axis s_l,r")
    # The region: per line across the axis the feasible interval, drawn as thin segments.
    for k, r in enumerate(reg):
        ax.plot([float(r["lower_x"]), float(r["upper_x"])], [float(r["lower_y"]),
                                                             float(r["upper_y"])],
                color="tab:green", alpha=0.5, lw=1.5, label="CoM region" if k == 0 else None)
    c0 = (float(td["com0_x"]), float(td["com0_y"]))
    c1 = (float(td["com_x"]), float(td["com_y"]))
    ax.plot(*c0, "o", color="tab:red", mec="k", label="touchdown CoM, nominal")
    ax.plot(*c1, "o", color="tab:green", mec="k", label="touchdown CoM, adjusted")
    ax.annotate("", c1, c0, arrowprops=dict(arrowstyle="->", color="k"))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")


def main():
    if len(sys.argv) < 4 or sys.argv[1] not in ("sections", "regions"):
        sys.stderr.write(__doc__)
        return 2
    kind, d, bound = sys.argv[1], sys.argv[2], float(sys.argv[3])
    all_tds = rows(os.path.join(d, "touchdowns.csv"))
    all_data = rows(os.path.join(d, kind + ".csv"))
    tds = [r for r in all_tds if abs(float(r["max_knee_bend"]) - bound) < 1e-12]
    picks = sys.argv[4:]
    if not picks:
        seen = []
        for r in tds:
            if stem(r["plan"]) not in [p.split(":")[0] for p in seen]:
                seen.append("%s:%s" % (stem(r["plan"]), r["step"]))
        picks = seen
    fig, axes = plt.subplots(1, len(picks), figsize=(5.2 * len(picks), 4.8), squeeze=False)
    for ax, pick in zip(axes[0], picks):
        parts = pick.split(":")
        name, step = parts[0], parts[1]
        b = float(parts[2]) if len(parts) > 2 else bound

        def mine(r):
            return (stem(r["plan"]) == name and r["step"] == step and
                    abs(float(r["max_knee_bend"]) - b) < 1e-12)

        td = [r for r in all_tds if mine(r)]
        if not td:
            sys.stderr.write("plot_timing_geometry.py: no touchdown %s at bound %g\n" % (pick, b))
            return 2
        part = [r for r in all_data if mine(r)]
        (sections if kind == "sections" else regions)(ax, part, td[0])
        ax.set_title(title(td[0]), fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, loc="upper right")
    fig.suptitle(("Hip feasible region between the feet (Figure 4.3 analog)" if kind ==
                  "sections" else "CoM feasibility region at touchdown (Figure 4.4 analog)") +
                 "", fontsize=10)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(d, kind + "." + ext), dpi=130)
    return 0


if __name__ == "__main__":
    sys.exit(main())
