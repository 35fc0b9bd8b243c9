#!/usr/bin/python3
"""Overhead of footstep_mpc.solve_qp over the same C++ call, measured side by side.

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench_python_overhead.py [--calls 20000] [--rounds 5]

The QP is the real-time one of bench_realtime_qp (n = 6, m = 12 inequalities, 3 active at the
planted optimum). For each solver, rounds alternate between Python (solve_qp on NumPy arrays,
each call timed with perf_counter_ns) and C++ (the function solve_qp calls after converting its
arguments, timed with steady_clock inside the module on arguments converted once); the medians
over all calls and their difference are printed. The difference is what the binding costs:
argument conversion (NumPy -> Eigen, dense -> sparse), the dispatch, releasing the GIL and the
result object.
"""

import argparse
import statistics
import time

import numpy as np

import footstep_mpc as fm
from footstep_mpc._core import testing


def python_times(d, solver, calls):
    P, q, G, h = d["P"], d["q"], d["G"], d["h"]
    out = []
    clock = time.perf_counter_ns
    solve = fm.solve_qp
    for _ in range(calls):
        t0 = clock()
        r = solve(P, q, G, h, solver=solver)
        out.append((clock() - t0) * 1e-9)
    assert r.status == "solved"
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=20000, help="calls per round and side")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    d = testing.realtime_qp()
    r = fm.solve_qp(d["P"], d["q"], d["G"], d["h"], solver="active_set")
    assert r.status == "solved" and np.abs(r.x - d["x"]).max() < 1e-9
    print("real-time QP n = %d, m = %d; %d rounds x %d calls per side" % (len(d["q"]), len(d["h"]), args.rounds, args.calls))
    print("%-11s %12s %12s %12s" % ("solver", "python [us]", "c++ [us]", "overhead [us]"))
    for solver in ["active_set", "ipm"]:
        py_t, cxx_t = [], []
        for _ in range(args.rounds):
            py_t += python_times(d, solver, args.calls)
            cxx_t += testing.time_cxx_solve_qp(d["P"], d["q"], d["G"], d["h"], solver, args.calls)
        mp, mc = statistics.median(py_t) * 1e6, statistics.median(cxx_t) * 1e6
        print("%-11s %12.2f %12.2f %12.2f" % (solver, mp, mc, mp - mc))


if __name__ == "__main__":
    main()
