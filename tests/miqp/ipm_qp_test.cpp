// Interior point on QPs and LPs: KKT conditions on random strictly convex QPs (both KKT back
// ends), closed-form optima, limits, updates and input validation.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Gen {
  std::mt19937 rng;
  explicit Gen(unsigned seed) : rng(seed) {}
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(rng); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  Eigen::MatrixXd matrix(int r, int c, double density) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(r, c);
    for (int i = 0; i < r; ++i) {
      for (int j = 0; j < c; ++j) {
        if (uniform(0, 1) < density) M(i, j) = normal();
      }
    }
    return M;
  }
  Eigen::VectorXd vector(int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = normal();
    return v;
  }
};

/// Random strictly convex QP with p equalities, k inequalities and partly finite bounds, feasible
/// by construction (a random point x0 satisfies everything, some inequalities tightly).
DenseProblem random_qp(unsigned seed, int n, int p, int k, double density = 0.5) {
  Gen g(seed);
  DenseProblem d;
  Eigen::MatrixXd L = g.matrix(n, n, density);
  d.P = L * L.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  d.q = g.vector(n);
  d.r = g.normal();
  Eigen::VectorXd x0 = g.vector(n);
  Eigen::MatrixXd Aeq = g.matrix(p, n, density);
  Eigen::MatrixXd Ain = g.matrix(k, n, density);
  d.A.resize(p + k, n);
  d.A << Aeq, Ain;
  d.b.resize(p + k);
  d.b.head(p) = Aeq * x0;
  for (int i = 0; i < k; ++i) {
    const double slack = (g.uniform(0, 1) < 0.3) ? 0.0 : g.uniform(0, 1);
    d.b[p + i] = Ain.row(i).dot(x0) + slack;
  }
  d.cones = {{ConeType::zero, p}, {ConeType::nonnegative, k}};
  d.lb.resize(n);
  d.ub.resize(n);
  for (int i = 0; i < n; ++i) {
    d.lb[i] = (g.uniform(0, 1) < 0.6) ? x0[i] - g.uniform(0, 1) : -kInf;
    d.ub[i] = (g.uniform(0, 1) < 0.6) ? x0[i] + g.uniform(0, 1) : kInf;
  }
  return d;
}

/// KKT conditions of the original problem, checked here independently of the solver:
/// primal feasibility (cones, bounds), stationarity Px + q + Aᵀz + y = 0, z ∈ K*, and
/// complementarity of cone rows and of the bounds.
void expect_kkt(const DenseProblem& d, const Result& res, double tol) {
  const Eigen::VectorXd& x = res.x;
  const double scale = 1.0 + std::max(d.q.lpNorm<Eigen::Infinity>(),
                                      d.b.size() ? d.b.lpNorm<Eigen::Infinity>() : 0.0);
  ASSERT_EQ(x.size(), d.q.size());
  if (d.b.size() > 0) {
    EXPECT_LE((d.A * x + res.s - d.b).lpNorm<Eigen::Infinity>(), tol * scale);
  }
  Eigen::VectorXd stat = d.P * x + d.q + res.y;
  if (d.b.size() > 0) stat += d.A.transpose() * res.z;
  EXPECT_LE(stat.lpNorm<Eigen::Infinity>(), tol * scale);
  int off = 0;
  double comp = 0.0;
  for (const Cone& c : d.cones) {
    for (int i = off; i < off + c.dim; ++i) {
      if (c.type == ConeType::zero) {
        EXPECT_NEAR(res.s[i], 0.0, tol * scale);
      }
      if (c.type == ConeType::nonnegative) {
        EXPECT_GE(res.s[i], -tol * scale);
        EXPECT_GE(res.z[i], -tol * scale);
      }
    }
    if (c.type == ConeType::second_order) {
      EXPECT_GE(res.s[off] - res.s.segment(off + 1, c.dim - 1).norm(), -tol * scale);
      EXPECT_GE(res.z[off] - res.z.segment(off + 1, c.dim - 1).norm(), -tol * scale);
    }
    if (c.type != ConeType::zero) comp += res.s.segment(off, c.dim).dot(res.z.segment(off, c.dim));
    off += c.dim;
  }
  EXPECT_LE(std::abs(comp), tol * scale * scale);
  for (int i = 0; i < x.size(); ++i) {
    if (d.lb.size()) {
      EXPECT_GE(x[i], d.lb[i] - tol * scale);
    }
    if (d.ub.size()) {
      EXPECT_LE(x[i], d.ub[i] + tol * scale);
    }
    // y_i > 0 only at an active upper bound, y_i < 0 only at an active lower bound.
    if (res.y[i] > 0) {
      EXPECT_LE(res.y[i] * (d.ub[i] - x[i]), tol * scale * scale);
    }
    if (res.y[i] < 0) {
      EXPECT_LE(-res.y[i] * (x[i] - d.lb[i]), tol * scale * scale);
    }
  }
  const double obj = 0.5 * x.dot(d.P * x) + d.q.dot(x) + d.r;
  EXPECT_NEAR(res.info.objective, obj, 1e-9 * (1.0 + std::abs(obj)));
}

IpmSettings with_backend(KktBackend k) {
  IpmSettings s;
  s.kkt = k;
  return s;
}

TEST(IpmQp, RandomStrictlyConvexQpsSatisfyKktOnBothBackends) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const int n = 5 + static_cast<int>(seed % 4) * 5;
    const DenseProblem d = random_qp(seed, n, n / 4, n, 0.6);
    const Problem p = d.to_sparse();
    const Result dense = solve_ipm(p, with_backend(KktBackend::dense));
    const Result sparse = solve_ipm(p, with_backend(KktBackend::sparse));
    ASSERT_EQ(dense.status, Status::solved) << "seed " << seed;
    ASSERT_EQ(sparse.status, Status::solved) << "seed " << seed;
    SCOPED_TRACE(seed);
    expect_kkt(d, dense, 1e-7);
    expect_kkt(d, sparse, 1e-7);
    EXPECT_LE((dense.x - sparse.x).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + dense.x.norm()));
    EXPECT_NEAR(dense.info.objective, sparse.info.objective,
                1e-7 * (1.0 + std::abs(dense.info.objective)));
  }
}

TEST(IpmQp, RandomQpObjectivesAgreeWithIpopt) {
  for (unsigned seed = 31; seed <= 36; ++seed) {
    const Problem p = random_qp(seed, 15, 3, 20, 0.4).to_sparse();
    const Result ours = solve_ipm(p);
    const Result peer = solve_ipopt(p);
    ASSERT_EQ(ours.status, Status::solved) << "seed " << seed;
    ASSERT_EQ(peer.status, Status::solved) << "seed " << seed;
    EXPECT_NEAR(ours.info.objective, peer.info.objective,
                1e-6 * (1.0 + std::abs(peer.info.objective)))
        << "seed " << seed;
  }
}

TEST(IpmQp, LargerSparseQpSolvedWithoutEquilibrationToo) {
  const DenseProblem d = random_qp(77, 120, 20, 150, 0.05);
  const Problem p = d.to_sparse();
  IpmSettings s;
  s.kkt = KktBackend::automatic;  // n + m > dense_threshold: sparse path
  const Result a = solve_ipm(p, s);
  s.equilibrate = false;
  const Result b = solve_ipm(p, s);
  ASSERT_EQ(a.status, Status::solved);
  ASSERT_EQ(b.status, Status::solved);
  expect_kkt(d, a, 1e-7);
  expect_kkt(d, b, 1e-7);
}

TEST(IpmQp, BoxProjectionHasClosedForm) {
  // min ½‖x - c‖² s.t. l ≤ x ≤ u  ⇒  x = clamp(c, l, u), y = c - x.
  Gen g(5);
  const int n = 8;
  DenseProblem d;
  d.P = Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd c = 3.0 * g.vector(n);
  d.q = -c;
  d.A.resize(0, n);
  d.b.resize(0);
  d.lb = Eigen::VectorXd::Constant(n, -1.0);
  d.ub = Eigen::VectorXd::Constant(n, 2.0);
  const Result res = solve_ipm(d.to_sparse());
  ASSERT_EQ(res.status, Status::solved);
  for (int i = 0; i < n; ++i) {
    const double xi = std::clamp(c[i], -1.0, 2.0);
    EXPECT_NEAR(res.x[i], xi, 1e-7);
    EXPECT_NEAR(res.y[i], c[i] - xi, 1e-7);
  }
}

TEST(IpmQp, LpOverBoxPicksTheCheaperBound) {
  Gen g(9);
  const int n = 10;
  DenseProblem d;
  d.P = Eigen::MatrixXd::Zero(n, n);
  d.q = g.vector(n);
  d.A.resize(0, n);
  d.b.resize(0);
  d.lb = -g.vector(n).cwiseAbs() - Eigen::VectorXd::Ones(n);
  d.ub = g.vector(n).cwiseAbs() + Eigen::VectorXd::Ones(n);
  for (KktBackend k : {KktBackend::dense, KktBackend::sparse}) {
    const Result res = solve_ipm(d.to_sparse(), with_backend(k));
    ASSERT_EQ(res.status, Status::solved);
    double expected = 0.0;
    for (int i = 0; i < n; ++i) {
      const double xi = d.q[i] > 0 ? d.lb[i] : d.ub[i];
      expected += d.q[i] * xi;
      EXPECT_NEAR(res.x[i], xi, 1e-6);
    }
    EXPECT_NEAR(res.info.objective, expected, 1e-7 * (1 + std::abs(expected)));
  }
}

TEST(IpmQp, LpOverSimplexAttainsSmallestCost) {
  // min cᵀx s.t. Σx = 1, x ≥ 0 (rows -x + s = 0, s ≥ 0): optimum min_i c_i at a vertex.
  const int n = 7;
  DenseProblem d;
  d.P = Eigen::MatrixXd::Zero(n, n);
  d.q.resize(n);
  d.q << 3.0, -1.0, 2.5, 0.5, -0.25, 4.0, 1.0;
  d.A.resize(n + 1, n);
  d.A.row(0).setOnes();
  d.A.bottomRows(n) = -Eigen::MatrixXd::Identity(n, n);
  d.b = Eigen::VectorXd::Zero(n + 1);
  d.b[0] = 1.0;
  d.cones = {{ConeType::zero, 1}, {ConeType::nonnegative, n}};
  const Result res = solve_ipm(d.to_sparse());
  ASSERT_EQ(res.status, Status::solved);
  EXPECT_NEAR(res.info.objective, -1.0, 1e-7);
  EXPECT_NEAR(res.x[1], 1.0, 1e-6);
  // Dual: z_0 = -min c, and the reduced costs are the multipliers of x ≥ 0.
  EXPECT_NEAR(res.z[0], 1.0, 1e-6);
  expect_kkt(d, res, 1e-7);
}

TEST(IpmQp, UnconstrainedQpSolvesNormalEquations) {
  const DenseProblem base = random_qp(3, 6, 0, 0);
  DenseProblem d = base;
  d.A.resize(0, 6);
  d.b.resize(0);
  d.cones.clear();
  d.lb.resize(0);
  d.ub.resize(0);
  const Result res = solve_ipm(d.to_sparse());
  ASSERT_EQ(res.status, Status::solved);
  const Eigen::VectorXd xs = d.P.ldlt().solve(-d.q);
  EXPECT_LE((res.x - xs).lpNorm<Eigen::Infinity>(), 1e-7 * (1 + xs.norm()));
}

TEST(IpmQp, IterationLimitIsHonoured) {
  const Problem p = random_qp(11, 15, 3, 20).to_sparse();
  IpmSettings s;
  s.max_iterations = 2;
  const Result res = solve_ipm(p, s);
  EXPECT_EQ(res.status, Status::max_iterations);
  EXPECT_EQ(res.info.iterations, 2);
  EXPECT_EQ(res.x.size(), 15);
  EXPECT_TRUE(res.x.allFinite());
}

TEST(IpmQp, TimeLimitIsHonoured) {
  const Problem p = random_qp(12, 30, 5, 40).to_sparse();
  IpmSettings s;
  s.time_limit_s = 1e-12;
  const Result res = solve_ipm(p, s);
  EXPECT_EQ(res.status, Status::time_limit);
  EXPECT_LE(res.info.iterations, 1);
}

TEST(IpmQp, NanDataIsRefusedAtSetup) {
  Problem p = random_qp(13, 5, 1, 4).to_sparse();
  Problem bad_q = p;
  bad_q.q[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_ipm(bad_q), std::invalid_argument);
  Problem bad_b = p;
  bad_b.b[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_ipm(bad_b), std::invalid_argument);
  Problem bad_a = p;
  bad_a.A.coeffRef(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_ipm(bad_a), std::invalid_argument);
  IpmSettings s;
  s.eps_abs = -1.0;
  EXPECT_THROW(solve_ipm(p, s), std::invalid_argument);
}

TEST(IpmQp, UpdatesMatchAFreshSetup) {
  DenseProblem d = random_qp(21, 12, 2, 14);
  Ipm ipm;
  ipm.setup(d.to_sparse());
  ASSERT_EQ(ipm.solve().status, Status::solved);
  Gen g(22);
  d.q += 0.3 * g.vector(12);
  d.b.tail(14) += 0.2 * g.vector(14).cwiseAbs();
  for (int i = 0; i < 12; ++i) {
    if (std::isfinite(d.ub[i])) d.ub[i] += 0.1;
    if (std::isfinite(d.lb[i])) d.lb[i] -= 0.05;
  }
  ipm.update_q(d.q);
  ipm.update_b(d.b);
  ipm.update_bounds(d.lb, d.ub);
  const Result updated = ipm.solve();
  const Result fresh = solve_ipm(d.to_sparse());
  ASSERT_EQ(updated.status, Status::solved);
  ASSERT_EQ(fresh.status, Status::solved);
  expect_kkt(d, updated, 1e-7);
  EXPECT_NEAR(updated.info.objective, fresh.info.objective,
              1e-7 * (1 + std::abs(fresh.info.objective)));
  // A bound that changes from finite to infinite would change the row structure.
  Eigen::VectorXd ub = d.ub;
  int finite = 0;
  while (!std::isfinite(ub[finite])) ++finite;
  ub[finite] = kInf;
  EXPECT_THROW(ipm.update_bounds(d.lb, ub), std::invalid_argument);
  EXPECT_THROW(ipm.update_q(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::miqp
