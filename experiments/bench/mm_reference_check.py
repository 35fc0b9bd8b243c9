#!/usr/bin/python3
"""Third, independent solve of Maros-Meszaros problems whose reference.csv value disagrees with
both our interior point and Ipopt: CVXOPT's cone QP solver (python3-cvxopt, a different
primal-dual method and KKT solver) at tight tolerances, and, for separable problems with few
equality rows (HUES-MOD, HUESTIS), the exact dual: x(λ) = clip(-(q + Aᵀλ)/p, l, u) and a
semismooth Newton iteration on A x(λ) = b to machine precision.

    /usr/bin/python3 experiments/bench/mm_reference_check.py ../shared/data/maros_meszaros \
        HUES-MOD HUESTIS LISWET8
"""
import math
import sys

import numpy as np


def read_qps(path):
    """Free-format MPS/QPS with ROWS, COLUMNS, RHS, RANGES, BOUNDS, QUADOBJ (lower triangle)."""
    rows, obj_row, section = {}, None, None
    cols, col_of = [], {}
    a_ent, q_ent, c = [], [], {}
    rhs, obj_const = {}, 0.0
    lb, ub = {}, {}
    with open(path) as f:
        for line in f:
            if not line.strip() or line.startswith("*"):
                continue
            if not line[0].isspace():
                section = line.split()[0]
                continue
            t = line.split()
            if section == "ROWS":
                if t[0] == "N" and obj_row is None:
                    obj_row = t[1]
                elif t[0] != "N":
                    rows[t[1]] = (len(rows), t[0])
            elif section == "COLUMNS":
                if "MARKER" in t:
                    continue
                name = t[0]
                if name not in col_of:
                    col_of[name] = len(cols)
                    cols.append(name)
                j = col_of[name]
                for k in range(1, len(t) - 1, 2):
                    r, v = t[k], float(t[k + 1])
                    if r == obj_row:
                        c[j] = c.get(j, 0.0) + v
                    elif r in rows:
                        a_ent.append((rows[r][0], j, v))
            elif section == "RHS":
                for k in range(1, len(t) - 1, 2):
                    r, v = t[k], float(t[k + 1])
                    if r == obj_row:
                        obj_const = -v
                    else:
                        rhs[rows[r][0]] = v
            elif section == "RANGES":
                raise ValueError("RANGES not supported by this checker")
            elif section == "BOUNDS":
                kind, j = t[0], col_of[t[2]]
                v = float(t[3]) if len(t) > 3 else 0.0
                if kind == "UP":
                    ub[j] = v
                elif kind == "LO":
                    lb[j] = v
                elif kind == "FX":
                    lb[j] = ub[j] = v
                elif kind == "FR":
                    lb[j], ub[j] = -math.inf, math.inf
                elif kind == "MI":
                    lb[j] = -math.inf
                elif kind == "PL":
                    ub[j] = math.inf
                else:
                    raise ValueError("bound type " + kind)
            elif section == "QUADOBJ":
                q_ent.append((col_of[t[0]], col_of[t[1]], float(t[2])))
    n, m = len(cols), len(rows)
    import scipy.sparse as sp

    A = sp.coo_matrix(([v for _, _, v in a_ent], ([i for i, _, _ in a_ent], [j for _, j, _ in a_ent])),
                      shape=(m, n)).tocsr()
    qi, qj, qv = [], [], []
    for i, j, v in q_ent:
        qi.append(i), qj.append(j), qv.append(v)
        if i != j:
            qi.append(j), qj.append(i), qv.append(v)
    P = sp.coo_matrix((qv, (qi, qj)), shape=(n, n)).tocsc()
    q = np.array([c.get(j, 0.0) for j in range(n)])
    b = np.array([rhs.get(i, 0.0) for i in range(m)])
    kinds = [None] * m
    for _, (i, k) in rows.items():
        kinds[i] = k
    l = np.array([lb.get(j, 0.0) for j in range(n)])
    u = np.array([ub.get(j, math.inf) for j in range(n)])
    return P, q, obj_const, A, b, kinds, l, u


def objective(P, q, r, x):
    return 0.5 * x @ (P @ x) + q @ x + r


def solve_cvxopt(P, q, A, b, kinds, l, u, tol):
    import cvxopt
    import scipy.sparse as sp
    from cvxopt import solvers

    def spm(M):
        M = sp.coo_matrix(M)
        return cvxopt.spmatrix(M.data.tolist(), M.row.tolist(), M.col.tolist(), size=M.shape)

    n = P.shape[0]
    eq = [i for i, k in enumerate(kinds) if k == "E"]
    le = [i for i, k in enumerate(kinds) if k == "L"]
    ge = [i for i, k in enumerate(kinds) if k == "G"]
    G_blocks, h_parts = [], []
    if le:
        G_blocks.append(A[le]), h_parts.append(b[le])
    if ge:
        G_blocks.append(-A[ge]), h_parts.append(-b[ge])
    fu = np.where(np.isfinite(u))[0]
    fl = np.where(np.isfinite(l))[0]
    I = sp.identity(n, format="csr")
    if len(fu):
        G_blocks.append(I[fu]), h_parts.append(u[fu])
    if len(fl):
        G_blocks.append(-I[fl]), h_parts.append(-l[fl])
    G = sp.vstack(G_blocks).tocsr()
    h = np.concatenate(h_parts)
    solvers.options.update({"abstol": tol, "reltol": tol, "feastol": tol, "maxiters": 200,
                            "show_progress": False})
    args = [spm(P), cvxopt.matrix(q), spm(G), cvxopt.matrix(h)]
    if eq:
        args += [spm(A[eq]), cvxopt.matrix(b[eq])]
    sol = solvers.qp(*args)
    return np.array(sol["x"]).ravel(), sol["status"]


def solve_separable_dual(P, q, A, b, kinds, l, u):
    """Separable P = diag(p) > 0 and equality rows only: maximize the concave dual
    D(λ) = min_{l≤x≤u} ½xᵀPx + qᵀx + λᵀ(Ax - b), attained at x(λ) = clip(-(q + Aᵀλ)/p, l, u),
    by Newton steps (gradient A x(λ) - b, Hessian -A_F P_F⁻¹ A_Fᵀ over the unclipped variables)
    with backtracking; returns x(λ*) once A x = b holds to rounding level."""
    p = P.diagonal()
    if P.nnz != np.count_nonzero(p) or np.any(p <= 0) or any(k != "E" for k in kinds):
        return None
    Ad = A.toarray()

    def at(lam):
        v = -(q + Ad.T @ lam) / p
        x = np.clip(v, l, u)
        d = 0.5 * p @ (x * x) + q @ x + lam @ (Ad @ x - b)
        return x, v, d

    lam = np.zeros(A.shape[0])
    x, v, d = at(lam)
    for _ in range(500):
        g = Ad @ x - b
        if np.max(np.abs(g)) <= 1e-14 * (1 + np.max(np.abs(b)) + np.max(np.abs(Ad) @ np.abs(x))):
            break
        free = (v > l) & (v < u)
        H = (Ad[:, free] / p[free]) @ Ad[:, free].T
        step = np.linalg.solve(H + 1e-12 * (1 + np.trace(H)) * np.eye(len(lam)), g)
        t = 1.0
        while t > 1e-12:
            x2, v2, d2 = at(lam + t * step)
            if d2 >= d - 1e-15 * abs(d):
                break
            t *= 0.5
        lam, x, v, d = lam + t * step, x2, v2, d2
    return x


def violation(A, b, kinds, l, u, x):
    """Largest violation of a row or bound relative to 1 + |rhs| (the bench's check)."""
    ax = A @ x
    worst = 0.0
    for i, k in enumerate(kinds):
        v = abs(ax[i] - b[i]) if k == "E" else max(0.0, (ax[i] - b[i]) if k == "L" else (b[i] - ax[i]))
        worst = max(worst, v / (1 + abs(b[i])))
    worst = max(worst, np.max(np.maximum(l - x, 0) / (1 + np.abs(np.where(np.isfinite(l), l, 0)))))
    worst = max(worst, np.max(np.maximum(x - u, 0) / (1 + np.abs(np.where(np.isfinite(u), u, 0)))))
    return worst


def main():
    folder, names = sys.argv[1], sys.argv[2:]
    refs = {}
    with open(folder + "/reference.csv") as f:
        next(f)
        for line in f:
            k, v = line.strip().split(",")
            refs[k] = float(v)
    for name in names:
        P, q, r, A, b, kinds, l, u = read_qps(folder + "/" + name + ".QPS")
        line = "%-9s reference.csv %.8e" % (name, refs.get(name, math.nan))
        for tol in (1e-8, 1e-11):
            x, status = solve_cvxopt(P, q, A, b, kinds, l, u, tol)
            line += "  cvxopt(tol %.0e: %s) %.10e (max violation %.1e)" % (
                tol, status, objective(P, q, r, x), violation(A, b, kinds, l, u, x))
        xd = solve_separable_dual(P, q, A, b, kinds, l, u)
        if xd is not None:
            line += "  exact dual %.10e" % objective(P, q, r, xd)
        print(line, flush=True)


if __name__ == "__main__":
    main()
