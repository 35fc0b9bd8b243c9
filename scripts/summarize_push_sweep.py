#!/usr/bin/python3
"""Markdown table of a push sweep's results.csv (Figures 3.8-3.11 analogs): per group of the
--group columns, the maximum recoverable push over the directions (min / mean / max, forward 0
deg, left 90, backward 180, right 270 deg), the capturability bound (capture_bound_push_n) and the fraction
max_push_n / bound (min / mean / max), in body weights (--scale). Rows whose push exceeds the
bound are listed after the table. Standard library only."""
import argparse
import csv
import sys
from collections import OrderedDict


def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def stats(xs):
    xs = [x for x in xs if x == x]
    if not xs:
        return "-"
    return "%.2f / %.2f / %.2f" % (min(xs), sum(xs) / len(xs), max(xs))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv")
    ap.add_argument("--group", default="variant,speed,plan.step_length")
    ap.add_argument("--scale", type=float, default=156.0 * 9.81)
    ap.add_argument("--push", default="max_push_n")
    ap.add_argument("--bound", default="capture_bound_push_n")
    a = ap.parse_args()
    with open(a.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit("no rows in " + a.csv)
    keys = [k for k in a.group.split(",") if k and k in rows[0]]
    groups = OrderedDict()
    for r in rows:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    print("| " + " | ".join(keys) + " | max push min / mean / max | at 0 / 90 / 180 / 270° | "
          "bound min / mean / max | bound at 0 / 90 / 180 / 270° | fraction min / mean / max |")
    print("|" + "---|" * (len(keys) + 5))
    over = []
    for key, rs in groups.items():
        by_dir = {int(round(num(r["push.direction_deg"]))): r for r in rs}

        def at(col):
            out = []
            for d in (0, 90, 180, 270):
                r = by_dir.get(d)
                v = num(r[col]) / a.scale if r else float("nan")
                out.append("%.2f" % v if v == v else "-")
            return " / ".join(out)

        pushes = [num(r[a.push]) / a.scale for r in rs]
        bounds = [num(r[a.bound]) / a.scale for r in rs]
        fr = [num(r[a.push]) / num(r[a.bound]) for r in rs if num(r[a.bound]) > 0]
        high = [r for r in rs if r.get(a.push + "_status") == "succeeds_at_high"]
        print("| " + " | ".join(key) + " | %s%s | %s | %s | %s | %s |" % (
            stats(pushes), " (%d at top)" % len(high) if high else "", at(a.push),
            stats(bounds), at(a.bound), stats(fr)))
        for r in rs:
            if num(r[a.push]) > num(r[a.bound]):
                over.append((key, r["push.direction_deg"], num(r[a.push]), num(r[a.bound])))
    print()
    if over:
        print("Rows above their bound (%d):" % len(over))
        for key, d, p, b in over:
            print("- %s, %s deg: %.0f N > bound %.0f N (%.3f)" % (", ".join(key), d, p, b, p / b))
    else:
        print("No row exceeds its bound.")


if __name__ == "__main__":
    main()
