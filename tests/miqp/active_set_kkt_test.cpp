// Correctness of the Goldfarb-Idnani active-set solver: KKT conditions on seeded random QPs,
// an independent reference by enumeration of active sets, hot/warm starts, infeasibility and
// degenerate constraint sets.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "fmpc/miqp/active_set.hpp"

namespace fmpc::miqp {
namespace {

struct Qp {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  Eigen::MatrixXd A_eq;
  Eigen::VectorXd b_eq;
  Eigen::MatrixXd A_in;
  Eigen::VectorXd b_in;
};

Eigen::MatrixXd gaussian(std::mt19937& rng, int r, int c) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd M(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) M(i, j) = N(rng);
  return M;
}

// Feasible by construction (x0 satisfies every row, inequalities with slack in [0, 1)); the
// gradient is large enough that several inequalities are active at the optimum.
Qp random_qp(std::mt19937& rng, int n, int m_eq, int m_in, double g_scale = 3.0) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Qp p;
  const Eigen::MatrixXd M = gaussian(rng, n, n);
  p.H = M.transpose() * M / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  p.g = g_scale * gaussian(rng, n, 1);
  p.A_eq = gaussian(rng, m_eq, n);
  p.A_in = gaussian(rng, m_in, n);
  const Eigen::VectorXd x0 = gaussian(rng, n, 1);
  p.b_eq = p.A_eq * x0;
  p.b_in = p.A_in * x0;
  for (int i = 0; i < m_in; ++i) p.b_in[i] += U(rng);
  return p;
}

struct Kkt {
  double stationarity, primal_eq, primal_in, dual_sign, complementarity;
};

Kkt kkt(const Qp& p, const ActiveSetResult& r) {
  Kkt k{};
  const Eigen::VectorXd st =
      p.H * r.x + p.g + p.A_eq.transpose() * r.y_eq + p.A_in.transpose() * r.z_in;
  k.stationarity = st.cwiseAbs().maxCoeff();
  k.primal_eq = p.b_eq.size() ? (p.A_eq * r.x - p.b_eq).cwiseAbs().maxCoeff() : 0.0;
  const Eigen::VectorXd slack = p.b_in - p.A_in * r.x;
  k.primal_in = p.b_in.size() ? std::max(0.0, -slack.minCoeff()) : 0.0;
  k.dual_sign = p.b_in.size() ? std::max(0.0, -r.z_in.minCoeff()) : 0.0;
  k.complementarity = p.b_in.size() ? slack.cwiseProduct(r.z_in).cwiseAbs().maxCoeff() : 0.0;
  return k;
}

void expect_kkt(const Qp& p, const ActiveSetResult& r, double tol) {
  const Kkt k = kkt(p, r);
  EXPECT_LE(k.stationarity, tol);
  EXPECT_LE(k.primal_eq, tol);
  EXPECT_LE(k.primal_in, tol);
  EXPECT_LE(k.dual_sign, tol);
  EXPECT_LE(k.complementarity, tol);
}

// Farkas certificate of infeasibility: A_eqᵀy + A_inᵀz = 0, z ≥ 0, b_eqᵀy + b_inᵀz < 0.
void expect_certificate(const Qp& p, const ActiveSetResult& r) {
  const Eigen::VectorXd combo = p.A_eq.transpose() * r.y_eq + p.A_in.transpose() * r.z_in;
  EXPECT_LE(combo.cwiseAbs().maxCoeff(), 1e-9);
  if (p.b_in.size()) {
    EXPECT_GE(r.z_in.minCoeff(), 0.0);
  }
  EXPECT_LT(p.b_eq.dot(r.y_eq) + p.b_in.dot(r.z_in), -1e-6);
}

const ActiveSetResult& solve_cold(ActiveSetQp& qp, const Qp& p, const ActiveSetSettings& s = {}) {
  qp.setup(p.H, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in, s);
  return qp.solve();
}

// Reference by enumeration: for every subset S of inequalities, solve the KKT system of the
// QP with the equalities and S held as equalities; keep the primal feasible point with
// nonnegative inequality multipliers (unique for strictly convex H).
struct Enumerated {
  bool feasible = false;
  Eigen::VectorXd x;
  double objective = std::numeric_limits<double>::infinity();
};

Enumerated enumerate(const Qp& p) {
  const int n = static_cast<int>(p.g.size());
  const int me = static_cast<int>(p.b_eq.size());
  const int mi = static_cast<int>(p.b_in.size());
  Enumerated best;
  for (unsigned mask = 0; mask < (1u << mi); ++mask) {
    std::vector<int> S;
    for (int i = 0; i < mi; ++i)
      if (mask & (1u << i)) S.push_back(i);
    const int k = me + static_cast<int>(S.size());
    if (k > n) continue;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + k, n + k);
    Eigen::VectorXd rhs(n + k);
    K.topLeftCorner(n, n) = p.H;
    rhs.head(n) = -p.g;
    for (int i = 0; i < me; ++i) {
      K.block(n + i, 0, 1, n) = p.A_eq.row(i);
      K.block(0, n + i, n, 1) = p.A_eq.row(i).transpose();
      rhs[n + i] = p.b_eq[i];
    }
    for (int j = 0; j < static_cast<int>(S.size()); ++j) {
      K.block(n + me + j, 0, 1, n) = p.A_in.row(S[j]);
      K.block(0, n + me + j, n, 1) = p.A_in.row(S[j]).transpose();
      rhs[n + me + j] = p.b_in[S[j]];
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (lu.rank() < n + k) continue;
    const Eigen::VectorXd sol = lu.solve(rhs);
    const Eigen::VectorXd x = sol.head(n);
    bool ok = true;
    for (int j = me; j < k; ++j) ok = ok && sol[n + j] >= -1e-10;
    if (mi) ok = ok && (p.A_in * x - p.b_in).maxCoeff() <= 1e-10;
    if (!ok) continue;
    const double obj = 0.5 * x.dot(p.H * x) + p.g.dot(x);
    if (obj < best.objective) {
      best.feasible = true;
      best.x = x;
      best.objective = obj;
    }
  }
  return best;
}

TEST(ActiveSetKkt, RandomQpsSatisfyKktTo1e9) {
  std::mt19937 rng(20240601);
  const int sizes[] = {2, 3, 5, 8, 13, 20, 30, 45, 60};
  int active_total = 0, solves = 0;
  for (const int n : sizes) {
    for (int rep = 0; rep < 6; ++rep) {
      const int m_eq = rep % 3 == 0 ? 0 : 1 + static_cast<int>(rng() % (n / 2 + 1));
      const int m_in = 2 * n;
      const Qp p = random_qp(rng, n, std::min(m_eq, n - 1), m_in);
      ActiveSetQp qp;
      const ActiveSetResult& r = solve_cold(qp, p);
      ASSERT_EQ(r.status, Status::solved) << "n=" << n << " rep=" << rep;
      expect_kkt(p, r, 1e-9);
      EXPECT_NEAR(r.objective, 0.5 * r.x.dot(p.H * r.x) + p.g.dot(r.x),
                  1e-12 * (1 + std::abs(r.objective)));
      // The reported active set is exactly the support of z_in.
      for (const int i : r.active_set.inequalities) {
        EXPECT_NEAR(p.A_in.row(i).dot(r.x), p.b_in[i], 1e-9);
      }
      active_total += static_cast<int>(r.active_set.inequalities.size());
      ++solves;
    }
  }
  EXPECT_GT(active_total, solves);  // the problems are not trivially unconstrained
}

TEST(ActiveSetKkt, MatchesEnumerationOfActiveSets) {
  std::mt19937 rng(7);
  int compared = 0;
  for (int rep = 0; rep < 300; ++rep) {
    const int n = 2 + static_cast<int>(rng() % 3);  // 2..4
    const int m_eq = static_cast<int>(rng() % 2);
    const int m_in = 1 + static_cast<int>(rng() % 8);  // 1..8
    const Qp p = random_qp(rng, n, m_eq, m_in, 4.0);
    const Enumerated ref = enumerate(p);
    ASSERT_TRUE(ref.feasible);
    ActiveSetQp qp;
    const ActiveSetResult& r = solve_cold(qp, p);
    ASSERT_EQ(r.status, Status::solved);
    EXPECT_LE((r.x - ref.x).cwiseAbs().maxCoeff(), 1e-9) << "rep " << rep;
    EXPECT_NEAR(r.objective, ref.objective, 1e-9 * (1 + std::abs(ref.objective)));
    ++compared;
  }
  EXPECT_EQ(compared, 300);
}

TEST(ActiveSetKkt, HotStartMatchesColdWithFewerIterations) {
  std::mt19937 rng(99);
  std::normal_distribution<double> N(0.0, 1.0);
  long hot_iters = 0, cold_iters = 0;
  for (const int n : {6, 20, 60}) {
    for (int rep = 0; rep < 10; ++rep) {
      Qp p = random_qp(rng, n, n / 6, 2 * n);
      ActiveSetQp hot;
      ASSERT_EQ(solve_cold(hot, p).status, Status::solved);
      for (int step = 0; step < 5; ++step) {
        for (int i = 0; i < n; ++i) p.g[i] *= 1.0 + 0.01 * N(rng);  // 1% perturbation
        hot.update_g(p.g);
        const ActiveSetResult& rh = hot.solve_hot();
        ASSERT_EQ(rh.status, Status::solved);
        ActiveSetQp cold;
        const ActiveSetResult& rc = solve_cold(cold, p);
        ASSERT_EQ(rc.status, Status::solved);
        EXPECT_LE((rh.x - rc.x).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_EQ(rh.active_set.inequalities, rc.active_set.inequalities);
        expect_kkt(p, rh, 1e-9);
        hot_iters += rh.iterations;
        cold_iters += rc.iterations;
      }
    }
  }
  EXPECT_LT(hot_iters * 4, cold_iters) << "hot " << hot_iters << " cold " << cold_iters;
}

TEST(ActiveSetKkt, WarmStartFromGivenSetMatchesCold) {
  std::mt19937 rng(1234);
  for (int rep = 0; rep < 20; ++rep) {
    const int n = 10;
    const Qp p = random_qp(rng, n, 2, 25);
    ActiveSetQp qp;
    const ActiveSetResult cold = solve_cold(qp, p);
    ASSERT_EQ(cold.status, Status::solved);
    // Exact warm set: no further change beyond re-adding it.
    const ActiveSetResult& exact = qp.solve(cold.active_set);
    ASSERT_EQ(exact.status, Status::solved);
    EXPECT_LE((exact.x - cold.x).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(exact.iterations, static_cast<int>(cold.active_set.inequalities.size()));
    // A wrong warm set (every inequality, duplicates included) still converges to the optimum.
    std::vector<int> all;
    for (int i = 0; i < 25; ++i) all.push_back(i);
    all.push_back(3);
    const ActiveSetResult& wrong = qp.solve(std::span<const int>(all));
    ASSERT_EQ(wrong.status, Status::solved);
    EXPECT_LE((wrong.x - cold.x).cwiseAbs().maxCoeff(), 1e-9);
    expect_kkt(p, wrong, 1e-9);
  }
}

TEST(ActiveSetKkt, UpdatesOfBoundsAndHessianMatchFreshSetup) {
  std::mt19937 rng(55);
  std::uniform_real_distribution<double> U(0.0, 0.5);
  Qp p = random_qp(rng, 8, 2, 16);
  ActiveSetQp qp;
  ASSERT_EQ(solve_cold(qp, p).status, Status::solved);
  for (int i = 0; i < 16; ++i) p.b_in[i] += U(rng);
  p.b_eq[0] += 0.1;
  const Eigen::MatrixXd M = gaussian(rng, 8, 8);
  p.H = M.transpose() * M / 8 + 0.2 * Eigen::MatrixXd::Identity(8, 8);
  qp.update_b_in(p.b_in);
  qp.update_b_eq(p.b_eq);
  qp.update_H(p.H);
  const ActiveSetResult updated = qp.solve_hot();
  ASSERT_EQ(updated.status, Status::solved);
  ActiveSetQp fresh;
  const ActiveSetResult& r = solve_cold(fresh, p);
  ASSERT_EQ(r.status, Status::solved);
  EXPECT_LE((updated.x - r.x).cwiseAbs().maxCoeff(), 1e-9);
  expect_kkt(p, updated, 1e-9);
}

TEST(ActiveSetKkt, ContradictoryInequalitiesArePrimalInfeasible) {
  std::mt19937 rng(3);
  for (int rep = 0; rep < 20; ++rep) {
    Qp p = random_qp(rng, 5, rep % 2, 8);
    // a x <= b and -a x <= -b - 1 cannot both hold.
    p.A_in.row(7) = -p.A_in.row(2);
    p.b_in[7] = -p.b_in[2] - 1.0;
    ActiveSetQp qp;
    const ActiveSetResult& r = solve_cold(qp, p);
    EXPECT_EQ(r.status, Status::primal_infeasible);
    expect_certificate(p, r);
  }
}

TEST(ActiveSetKkt, InfeasibleCombinationOfThreeRowsIsDetected) {
  // x1 ≤ 0, x2 ≤ 0, -x1 - x2 ≤ -1: infeasible, yet every pair is feasible.
  Qp p;
  p.H = Eigen::MatrixXd::Identity(2, 2);
  p.g = Eigen::Vector2d(1.0, -2.0);
  p.A_eq.resize(0, 2);
  p.b_eq.resize(0);
  p.A_in.resize(3, 2);
  p.A_in << 1, 0, 0, 1, -1, -1;
  p.b_in = Eigen::Vector3d(0.0, 0.0, -1.0);
  ActiveSetQp qp;
  const ActiveSetResult& r = solve_cold(qp, p);
  EXPECT_EQ(r.status, Status::primal_infeasible);
  expect_certificate(p, r);
  EXPECT_NEAR(r.z_in[0], r.z_in[2], 1e-12);  // the only certificate direction is (1, 1, 1)
  EXPECT_NEAR(r.z_in[1], r.z_in[2], 1e-12);
}

TEST(ActiveSetKkt, InconsistentEqualitiesArePrimalInfeasible) {
  std::mt19937 rng(11);
  Qp p = random_qp(rng, 4, 2, 3);
  p.A_eq.conservativeResize(3, 4);
  p.b_eq.conservativeResize(3);
  p.A_eq.row(2) = p.A_eq.row(0) + 2.0 * p.A_eq.row(1);
  p.b_eq[2] = p.b_eq[0] + 2.0 * p.b_eq[1] + 0.5;
  ActiveSetQp qp;
  const ActiveSetResult& bad = solve_cold(qp, p);
  EXPECT_EQ(bad.status, Status::primal_infeasible);
  expect_certificate(p, bad);
  // Consistent dependent equalities are redundant, not infeasible.
  p.b_eq[2] -= 0.5;
  const ActiveSetResult& r = solve_cold(qp, p);
  ASSERT_EQ(r.status, Status::solved);
  expect_kkt(p, r, 1e-9);
  // After update_b_eq makes them inconsistent again, a hot start must notice it.
  p.b_eq[2] += 0.5;
  qp.update_b_eq(p.b_eq);
  EXPECT_EQ(qp.solve_hot().status, Status::primal_infeasible);
  expect_certificate(p, qp.result());
}

TEST(ActiveSetKkt, DuplicateAndDependentRowsGiveTheSameOptimum) {
  std::mt19937 rng(17);
  for (int rep = 0; rep < 40; ++rep) {
    const int n = 4;
    const Qp base = random_qp(rng, n, 0, 6, 6.0);
    ActiveSetQp qp0;
    const ActiveSetResult ref = solve_cold(qp0, base);
    ASSERT_EQ(ref.status, Status::solved);
    // Degenerate copy: every row duplicated, plus sums of pairs of rows, tight at x where the
    // pair is tight (b = b_i + b_j) so that several constraints are active and dependent.
    Qp d = base;
    const int m = 6;
    d.A_in.resize(3 * m, n);
    d.b_in.resize(3 * m);
    d.A_in.topRows(m) = base.A_in;
    d.A_in.middleRows(m, m) = base.A_in;
    d.b_in.head(m) = base.b_in;
    d.b_in.segment(m, m) = base.b_in;
    for (int i = 0; i < m; ++i) {
      const int j = (i + 1) % m;
      d.A_in.row(2 * m + i) = base.A_in.row(i) + base.A_in.row(j);
      d.b_in[2 * m + i] = base.b_in[i] + base.b_in[j];
    }
    ActiveSetQp qp;
    const ActiveSetResult& r = solve_cold(qp, d);
    ASSERT_EQ(r.status, Status::solved) << "rep " << rep;
    EXPECT_LE((r.x - ref.x).cwiseAbs().maxCoeff(), 1e-9);
    expect_kkt(d, r, 1e-9);
    const Enumerated e = enumerate(base);
    EXPECT_LE((r.x - e.x).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(ActiveSetKkt, VertexWithMoreActiveRowsThanVariables) {
  // Square box with the diagonal cuts through its corner: at the optimum (1, 1) four
  // constraints are active in two dimensions.
  Qp p;
  p.H = Eigen::MatrixXd::Identity(2, 2);
  p.g = Eigen::Vector2d(-3.0, -3.0);
  p.A_eq.resize(0, 2);
  p.b_eq.resize(0);
  p.A_in.resize(4, 2);
  p.A_in << 1, 0, 0, 1, 1, 1, 2, 1;
  p.b_in = Eigen::Vector4d(1.0, 1.0, 2.0, 3.0);
  ActiveSetQp qp;
  const ActiveSetResult& r = solve_cold(qp, p);
  ASSERT_EQ(r.status, Status::solved);
  EXPECT_NEAR(r.x[0], 1.0, 1e-12);
  EXPECT_NEAR(r.x[1], 1.0, 1e-12);
  expect_kkt(p, r, 1e-12);
}

TEST(ActiveSetKkt, IterationLimitIsReported) {
  std::mt19937 rng(5);
  const Qp p = random_qp(rng, 30, 0, 60, 10.0);
  ActiveSetQp qp;
  ASSERT_GT(solve_cold(qp, p).iterations, 1);
  ActiveSetSettings s;
  s.max_iterations = 1;
  EXPECT_EQ(solve_cold(qp, p, s).status, Status::max_iterations);
}

TEST(ActiveSetKkt, NoConstraintsGivesNewtonStep) {
  std::mt19937 rng(8);
  const Qp p = random_qp(rng, 7, 0, 0);
  ActiveSetQp qp;
  const ActiveSetResult& r = solve_cold(qp, p);
  ASSERT_EQ(r.status, Status::solved);
  const Eigen::VectorXd x = -p.H.llt().solve(p.g);
  EXPECT_LE((r.x - x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(r.iterations, 0);
}

// Trailing variables with a diagonal Hessian and no coupling (as regularized contact-force
// magnitudes) are factored without a Cholesky of their block. Moving them to the front, where
// that shortcut does not apply, must give the same optimum.
TEST(ActiveSetKkt, DecoupledDiagonalTailMatchesPermutedOrder) {
  std::mt19937 rng(21);
  const int n_lead = 8, n_tail = 6, n = n_lead + n_tail;
  Qp p = random_qp(rng, n, 3, 12);
  p.H.topRightCorner(n_lead, n_tail).setZero();
  p.H.bottomLeftCorner(n_tail, n_lead).setZero();
  p.H.bottomRightCorner(n_tail, n_tail).setZero();
  for (int i = 0; i < n_tail; ++i) p.H(n_lead + i, n_lead + i) = 1e-3 * (1.0 + i);
  // Permutation that puts the tail first: x_perm = P x.
  Eigen::PermutationMatrix<Eigen::Dynamic> P(n);
  for (int i = 0; i < n; ++i) P.indices()[i] = i < n_lead ? n_tail + i : i - n_lead;
  Qp q;
  q.H = P * p.H * P.transpose();
  q.g = P * p.g;
  q.A_eq = p.A_eq * P.transpose();
  q.b_eq = p.b_eq;
  q.A_in = p.A_in * P.transpose();
  q.b_in = p.b_in;
  ActiveSetQp a, b;
  const ActiveSetResult& ra = solve_cold(a, p);
  const ActiveSetResult& rb = solve_cold(b, q);
  ASSERT_EQ(ra.status, Status::solved);
  ASSERT_EQ(rb.status, Status::solved);
  expect_kkt(p, ra, 1e-9);
  const Eigen::VectorXd xb = P.transpose() * rb.x;
  EXPECT_LE((ra.x - xb).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(ra.objective, rb.objective, 1e-10 * std::max(1.0, std::abs(ra.objective)));
}

// A decoupled tail entry that is not clearly positive is refused like any other H that is not
// positive definite.
TEST(ActiveSetKkt, DecoupledTailWithTinyPivotIsRefused) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(3, 3);
  H(2, 2) = 1e-20;
  const Eigen::VectorXd g = Eigen::VectorXd::Zero(3);
  ActiveSetQp qp;
  EXPECT_THROW(qp.setup(H, g, Eigen::MatrixXd(0, 3), Eigen::VectorXd(0), Eigen::MatrixXd(0, 3),
                        Eigen::VectorXd(0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::miqp
