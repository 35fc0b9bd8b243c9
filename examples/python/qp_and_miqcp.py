#!/usr/bin/python3
"""A QP and a MIQCP from NumPy with footstep_mpc.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/qp_and_miqcp.py [--out DIR]

The QP is passed as arrays (qpsolvers' conventions) to each convex solver. The MIQCP (an
integer point nearest to c inside a disk, a second-order cone objective) is built as arrays,
written as CBF and solved by the toolkit's branch-and-bound; its optimum is checked against
the enumeration of every integer point.
"""

import argparse
import itertools
import os
import tempfile

import numpy as np

import footstep_mpc as fm


def qp_example():
    rng = np.random.default_rng(3)
    n, m = 6, 12
    M = rng.standard_normal((n, n))
    P = M.T @ M + 0.1 * np.eye(n)
    q = rng.standard_normal(n)
    G = rng.standard_normal((m, n))
    h = rng.random(m)
    A = np.ones((1, n))
    b = np.array([1.0])
    print("QP: n = %d, %d inequalities, 1 equality, bounds -1 <= x <= 1" % (n, m))
    for solver in ["ipm", "active_set", "ipopt"]:
        r = fm.solve_qp(P, q, G, h, A, b, lb=-np.ones(n), ub=np.ones(n), solver=solver)
        kkt = P @ r.x + q + G.T @ r.z + A.T @ r.y + r.z_box
        print("  %-10s %-8s objective %.10f  |KKT| %.1e  %d iterations  %.0f us"
              % (solver, r.status, r.objective, np.abs(kkt).max(), r.info["iterations"],
                 r.info["wall_time"] * 1e6))


def write_cbf(path, c_obj, int_vars, cones, A, b):
    """CBF v3 of: minimize c_obj'x s.t. A x + b in K (cones: list of (type, dim), "Q" or "L+")."""
    n = len(c_obj)
    with open(path, "w") as f:
        f.write("VER\n3\n\nOBJSENSE\nMIN\n\nVAR\n%d 1\nF %d\n\n" % (n, n))
        f.write("INT\n%d\n%s\n\n" % (len(int_vars), "\n".join(str(i) for i in int_vars)))
        f.write("CON\n%d %d\n%s\n\n" % (A.shape[0], len(cones), "\n".join("%s %d" % k for k in cones)))
        nz = [(j, c) for j, c in enumerate(c_obj) if c != 0]
        f.write("OBJACOORD\n%d\n%s\n\n" % (len(nz), "\n".join("%d %r" % t for t in nz)))
        a = [(i, j, A[i, j]) for i in range(A.shape[0]) for j in range(n) if A[i, j] != 0]
        f.write("ACOORD\n%d\n%s\n\n" % (len(a), "\n".join("%d %d %r" % t for t in a)))
        bb = [(i, v) for i, v in enumerate(b) if v != 0]
        f.write("BCOORD\n%d\n%s\n" % (len(bb), "\n".join("%d %r" % t for t in bb)))


def miqcp_example(out):
    # Variables (x1, x2, t), x integer: minimize t s.t. ‖x - c‖ <= t and ‖x‖ <= R, as the cones
    # (t, x1 - c1, x2 - c2) and (R, x1, x2) in Q³.
    c = np.array([2.6, -1.4])
    R = 2.5
    A = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0], [0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    b = np.array([0, -c[0], -c[1], R, 0, 0])
    path = os.path.join(out, "nearest_integer_point.cbf")
    write_cbf(path, [0.0, 0.0, 1.0], [0, 1], [("Q", 3), ("Q", 3)], A, b)
    r = fm.solve_file(path)
    best = min((np.hypot(x1 - c[0], x2 - c[1]), (x1, x2))
               for x1, x2 in itertools.product(range(-3, 4), repeat=2) if x1 * x1 + x2 * x2 <= R * R)
    print("MIQCP: nearest integer point to %s inside the disk of radius %g" % (c, R))
    print("  bnb        %-8s x = (%g, %g), distance %.9f, %d nodes, gap %.1e"
          % (r.status, round(r.x[0]), round(r.x[1]), r.objective, r.nodes, r.gap))
    print("  enumerated          x = (%g, %g), distance %.9f" % (best[1][0], best[1][1], best[0]))
    assert r.status == "optimal" and abs(r.objective - best[0]) < 1e-6


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="folder for the CBF file (default: a temporary folder)")
    args = ap.parse_args()
    qp_example()
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        miqcp_example(args.out)
    else:
        with tempfile.TemporaryDirectory() as d:
            miqcp_example(d)
