"""solve_qp against the C++ core, planted optima, closed forms and Maros-Meszaros HS21."""

import os

import numpy as np
import pytest
import scipy.sparse as sp

import footstep_mpc as fm
from footstep_mpc._core import testing

CONVEX_KINDS = ["strictly_convex", "strictly_convex_bounds", "rank_deficient", "lp", "box"]
STRICT_KINDS = ["strictly_convex", "strictly_convex_bounds", "box"]
SEEDS = [1, 2, 3, 4, 5]


def qp_args(d):
    return {k: d[k] for k in ("P", "q", "G", "h", "A", "b", "lb", "ub")}


def stationarity(d, r):
    """‖Px + q + G'z + A'y + z_box‖∞ in qpsolvers' convention."""
    g = d["P"] @ r.x + d["q"]
    if d["G"] is not None:
        g += d["G"].T @ r.z
    if d["A"] is not None:
        g += d["A"].T @ r.y
    if d["lb"] is not None or d["ub"] is not None:
        g += r.z_box
    return np.abs(g).max()


def solvers_for(kind):
    return ["ipm", "ipopt"] + (["active_set"] if kind in STRICT_KINDS else [])


@pytest.mark.parametrize("kind", CONVEX_KINDS)
@pytest.mark.parametrize("seed", SEEDS)
def test_solve_qp_matches_the_cxx_core_and_the_planted_optimum(kind, seed):
    d = testing.problem(kind, seed)
    for solver in solvers_for(kind):
        r = fm.solve_qp(**qp_args(d), solver=solver)
        c = testing.solve_generated(kind, seed, solver)
        assert r.status == c.status == "solved", (solver, r.status, c.status)
        scale = max(1.0, abs(d["objective"]))
        # solve_qp has no objective constant: the generated problem's r is added back.
        assert abs(r.objective + d["r"] - d["objective"]) <= 1e-6 * scale, solver
        assert abs(r.objective + d["r"] - c.objective) <= 1e-7 * scale, solver
        if kind in STRICT_KINDS:  # x* unique
            np.testing.assert_allclose(r.x, d["x"], atol=1e-5, rtol=0)
            np.testing.assert_allclose(r.x, c.x, atol=1e-6, rtol=0)
        assert stationarity(d, r) <= 1e-5 * max(1.0, np.abs(d["q"]).max()), solver
        if d["G"] is not None:
            assert r.z.min() >= -1e-7 and r.z.shape == (d["G"].shape[0],)
        assert r.info["iterations"] > 0 or solver == "active_set"
        assert r.info["wall_time"] > 0.0


@pytest.mark.parametrize("kind", ["strictly_convex", "strictly_convex_bounds", "lp"])
def test_sparse_and_dense_arguments_give_the_same_solve(kind):
    d = testing.problem(kind, 7)
    dense = fm.solve_qp(**qp_args(d))
    args = qp_args(d)
    for k in ("P", "G", "A"):
        if args[k] is not None:
            args[k] = sp.csc_matrix(args[k])
    args["G"] = sp.coo_matrix(args["G"]) if args["G"] is not None else None
    sparse = fm.solve_qp(**args)
    assert sparse.status == dense.status == "solved"
    np.testing.assert_array_equal(sparse.x, dense.x)


def test_hs21_by_hand_and_from_its_qps_file(shared_dir):
    # HS21: minimize 0.01 x1² + x2² - 100 s.t. 10 x1 - x2 >= 10, 2 <= x1 <= 50, -50 <= x2 <= 50;
    # optimum x = (2, 0), 0.04 without the constant, -99.96 with it.
    P = np.diag([0.02, 2.0])
    q = np.zeros(2)
    G = np.array([[-10.0, 1.0]])
    h = np.array([-10.0])
    for solver in ["ipm", "active_set", "ipopt"]:
        r = fm.solve_qp(P, q, G, h, lb=np.array([2.0, -50.0]), ub=np.array([50.0, 50.0]), solver=solver)
        assert r.status == "solved"
        np.testing.assert_allclose(r.x, [2.0, 0.0], atol=1e-6)
        assert abs(r.objective - 0.04) < 1e-7
        # x1 = 2 at its lower bound: z_box[0] < 0 (this convention), the row inactive.
        assert r.z_box[0] < 0 and abs(r.z[0]) < 1e-6
    path = os.path.join(shared_dir, "data", "maros_meszaros", "HS21.QPS")
    if not os.path.exists(path):
        pytest.skip("shared data absent: %s (HS21.QPS from the Maros-Meszaros set)" % path)
    f = fm.solve_file(path)
    assert f.status == "solved" and f.gap is None and f.nodes is None
    assert abs(f.objective - (-99.96)) < 1e-6
    np.testing.assert_allclose(f.x, [2.0, 0.0], atol=1e-6)


def test_infeasible_and_unbounded_qps_have_the_right_status():
    for seed in SEEDS:
        d = testing.problem("primal_infeasible", seed)
        for solver in ["ipm", "active_set"]:
            r = fm.solve_qp(**qp_args(d), solver=solver)
            assert r.status == testing.solve_generated("primal_infeasible", seed, solver).status
            assert r.status == "primal_infeasible" and r.objective == np.inf
        d = testing.problem("dual_infeasible", seed)
        r = fm.solve_qp(**qp_args(d))
        assert r.status == "dual_infeasible" and r.objective == -np.inf
    # By hand: x <= -1 and x >= 1; and minimize -x over x >= 0.
    r = fm.solve_qp(np.eye(1), np.zeros(1), G=np.array([[1.0], [-1.0]]), h=np.array([-1.0, -1.0]))
    assert r.status == "primal_infeasible"
    r = fm.solve_qp(np.zeros((1, 1)), -np.ones(1), lb=np.zeros(1))
    assert r.status == "dual_infeasible"


def test_equality_duals_follow_qpsolvers_convention():
    # minimize ½‖x‖² s.t. x1 + x2 = 2: x = (1, 1), y = -1 (Px + q + A'y = 0).
    r = fm.solve_qp(np.eye(2), np.zeros(2), A=np.array([[1.0, 1.0]]), b=np.array([2.0]))
    assert r.status == "solved"
    np.testing.assert_allclose(r.x, [1.0, 1.0], atol=1e-8)
    np.testing.assert_allclose(r.y, [-1.0], atol=1e-7)
    assert r.z.shape == (0,)


def test_invalid_data_raises_value_error_naming_the_field():
    with pytest.raises(ValueError, match=r"P: expected 2 x 2"):
        fm.solve_qp(np.eye(3), np.zeros(2))
    with pytest.raises(ValueError, match=r"h: expected 1 entries"):
        fm.solve_qp(np.eye(2), np.zeros(2), G=np.ones((1, 2)), h=np.ones(2))
    with pytest.raises(ValueError, match=r"solver: expected"):
        fm.solve_qp(np.eye(2), np.zeros(2), solver="osqp")
    with pytest.raises(ValueError, match=r"[Ss]ymmetric|symmetr"):
        fm.solve_qp(np.array([[1.0, 1.0], [0.0, 1.0]]), np.zeros(2))
    with pytest.raises(ValueError, match=r"NaN|nan|finite"):
        fm.solve_qp(np.eye(2), np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match=r"positive definite"):
        fm.solve_qp(np.zeros((2, 2)), np.zeros(2), solver="active_set")
