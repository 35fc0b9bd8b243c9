#!/usr/bin/python3
"""A small sweep loaded into pandas with footstep_mpc.sweep().

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sweep_pandas.py [--out build/examples/sweep]

N-step capture margins of the LIPM (the `capturability` case kind, docs/sweeps.md) over the
minimum step time and the maximum step length, 2 threads; prints the capture margin table
and how many ICP offsets of 0.4 m are captured within 3 steps.
"""

import argparse
import shutil

import footstep_mpc as fm

SPEC = {
    "name": "example_capturability",
    "kind": "capturability",
    "base": {"com_height": 0.95, "max_steps": 3, "foot_radius": 0.05, "icp_offset": 0.4},
    "parameters": {
        "min_step_time": {"from": 0.3, "to": 0.9, "count": 4},
        "max_step_length": [0.4, 0.6, 0.8],
    },
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="build/examples/sweep")
    args = ap.parse_args()
    shutil.rmtree(args.out, ignore_errors=True)
    df = fm.sweep(SPEC, args.out, jobs=2)
    print("%d cases, spec hash %s" % (len(df), df.attrs["manifest"]["spec"]["hash"]))
    print(df.pivot(index="min_step_time", columns="max_step_length", values="margin_inf_m").round(3))
    print("captured within 3 steps:", int(df["captured"].sum()), "of", len(df))


if __name__ == "__main__":
    main()
