// `solved` means the original rows hold: on badly scaled QPs (rows and columns scaled over many
// orders of magnitude, so that one ∞-norm reference of the equilibrated problem lets small rows
// carry large relative residuals), every row of the returned x is checked here against the
// original data, |viol_i| ≤ 1.5 eps (1 + 2|b_i|) (a margin for rounding), whenever the status is
// `solved`; and on the two Maros-Meszaros problems that used to be reported solved with violated
// rows (QFORPLAN 2e-6, QPILOTNO 3e-4 after unscaling): solved only with rows within the bench's
// 1e-6 (1 + |b_i|).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/text_input.hpp"

namespace fmpc::miqp {
namespace {

/// Largest violation of row i (or bound) of the original problem relative to 1 + 2|b_i|.
double worst_row(const Problem& p, const Eigen::VectorXd& x) {
  const Eigen::VectorXd r = p.b - p.A * x;  // must lie in K
  double worst = 0.0;
  int row = 0;
  for (const Cone& c : p.cones) {
    for (int i = row; i < row + c.dim; ++i) {
      const double v = c.type == ConeType::zero ? std::abs(r[i]) : std::max(0.0, -r[i]);
      worst = std::max(worst, v / (1.0 + 2.0 * std::abs(p.b[i])));
    }
    row += c.dim;
  }
  for (Eigen::Index j = 0; j < p.lb.size(); ++j) {
    if (std::isfinite(p.lb[j]))
      worst = std::max(worst, (p.lb[j] - x[j]) / (1.0 + 2.0 * std::abs(p.lb[j])));
  }
  for (Eigen::Index j = 0; j < p.ub.size(); ++j) {
    if (std::isfinite(p.ub[j]))
      worst = std::max(worst, (x[j] - p.ub[j]) / (1.0 + 2.0 * std::abs(p.ub[j])));
  }
  return worst;
}

/// A feasible strictly convex QP, then rows scaled by 10^U(-6, 6) and columns by 10^U(-3, 3)
/// (the right-hand sides with their rows, bounds with their columns).
Problem badly_scaled_qp(unsigned seed, int n, int meq, int min) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> R(-6.0, 6.0), C(-3.0, 3.0), U(0.0, 1.0);
  const int m = meq + min;
  Eigen::MatrixXd M(n, n), A(m, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = N(rng);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = U(rng) < 0.5 ? N(rng) : 0.0;
  Eigen::MatrixXd P = M.transpose() * M / n + 1e-2 * Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd x0(n), q(n);
  for (int j = 0; j < n; ++j) {
    x0[j] = N(rng);
    q[j] = 10.0 * N(rng);
  }
  Eigen::VectorXd b = A * x0;
  for (int i = meq; i < m; ++i) b[i] += U(rng) < 0.5 ? 0.0 : U(rng);  // some active at x0
  Eigen::VectorXd lb = x0.array() - 2.0, ub = x0.array() + 2.0;
  // Scale: rows by r_i, columns x = D y (the problem in y).
  for (int i = 0; i < m; ++i) {
    const double ri = std::pow(10.0, R(rng));
    A.row(i) *= ri;
    b[i] *= ri;
  }
  Eigen::VectorXd d(n);
  for (int j = 0; j < n; ++j) d[j] = std::pow(10.0, C(rng));
  A = A * d.asDiagonal();
  P = d.asDiagonal() * P * d.asDiagonal();
  q = d.asDiagonal() * q;
  lb = lb.cwiseQuotient(d);
  ub = ub.cwiseQuotient(d);
  DenseProblem dp;
  dp.P = P;
  dp.q = q;
  dp.A = A;
  dp.b = b;
  dp.cones = {{ConeType::zero, meq}, {ConeType::nonnegative, min}};
  dp.lb = lb;
  dp.ub = ub;
  return dp.to_sparse();
}

TEST(IpmTermination, SolvedOnlyWhenEveryOriginalRowHoldsOnBadlyScaledQps) {
  int solved = 0, runs = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const Problem p = badly_scaled_qp(seed, 12, 3, 10);
    for (const double eps : {1e-5, 1e-7, 1e-8}) {
      for (const KktBackend k : {KktBackend::dense, KktBackend::sparse}) {
        IpmSettings s;
        s.eps_abs = s.eps_rel = eps;
        s.kkt = k;
        const Result r = solve_ipm(p, s);
        ++runs;
        if (r.status != Status::solved) continue;
        ++solved;
        EXPECT_LE(worst_row(p, r.x), 1.5 * eps)
            << "seed " << seed << " eps " << eps << " " << to_string(k) << ": `solved` with a row"
            << " of the original problem outside the tolerance";
      }
    }
  }
  // The property is only meaningful if most solves end solved.
  EXPECT_GE(solved, runs * 3 / 4) << solved << " of " << runs;
}

/// x ∈ R⁶, min ½‖x‖² + qᵀx with q ≈ -1e6: two equality rows through the origin (b = 0), a budget
/// row Σx ≤ 1e6 and one more inequality with b = 0. The budget row's right-hand side and |Ax|
/// near 1e6 make any ∞-norm reference 1e6, so a global relative test admits residuals of
/// eps·1e6 on the rows with b = 0; the equilibration (which balances A, not b) does not change
/// that. With the one global reference, the solver returned `solved` with equality rows violated
/// by up to 11 (18 of these 60 solves).
Problem budget_qp(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 6;
  DenseProblem d;
  d.P = Eigen::MatrixXd::Identity(n, n);
  d.q.resize(n);
  for (int j = 0; j < n; ++j) d.q[j] = -1e6 * (1.0 + 0.1 * N(rng));
  d.A.resize(4, n);
  for (int j = 0; j < n; ++j) {
    d.A(0, j) = N(rng);
    d.A(1, j) = N(rng);
    d.A(2, j) = 1.0;
    d.A(3, j) = N(rng);
  }
  d.b.resize(4);
  d.b << 0.0, 0.0, 1e6, 0.0;
  d.cones = {{ConeType::zero, 2}, {ConeType::nonnegative, 2}};
  return d.to_sparse();
}

TEST(IpmTermination, LargeRightHandSideElsewhereDoesNotLoosenTheRowsWithZeroRightHandSide) {
  int solved = 0, runs = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Problem p = budget_qp(seed);
    for (const double eps : {1e-3, 1e-4, 1e-5}) {
      IpmSettings s;
      s.eps_abs = s.eps_rel = eps;
      const Result r = solve_ipm(p, s);
      ++runs;
      if (r.status != Status::solved) {
        EXPECT_EQ(r.status, Status::almost_solved) << to_string(r.status);
        continue;
      }
      ++solved;
      EXPECT_LE(worst_row(p, r.x), 1.5 * eps) << "seed " << seed << " eps " << eps;
    }
  }
  EXPECT_GE(solved, runs / 2) << solved << " of " << runs;
}

std::string suite_dir() {
  const char* env = std::getenv("FMPC_SHARED_DIR");
  const std::string shared = env ? env : FMPC_SHARED_DIR;
  return shared + "/data/maros_meszaros";
}

class IpmTerminationMm : public ::testing::TestWithParam<const char*> {};

TEST_P(IpmTerminationMm, SolvedMeansTheBenchsRowCheckPasses) {
  const std::string file = suite_dir() + "/" + GetParam() + ".QPS";
  if (!std::filesystem::exists(file)) {
    GTEST_SKIP() << file << " not found (set FMPC_SHARED_DIR to the folder holding "
                 << "data/maros_meszaros)";
  }
  const Problem p = read_problem(file);
  const Result r = solve_ipm(p, IpmSettings{});
  const double viol = p.constraint_violation(r.x).scaled;  // the bench's per-row check
  if (r.status == Status::solved) {
    EXPECT_LE(viol, 1e-6) << GetParam() << " reported solved with rows violated by " << viol;
  } else {
    // Not solved: what is returned must say so honestly (a reduced-accuracy status).
    EXPECT_EQ(r.status, Status::almost_solved) << to_string(r.status);
  }
}

INSTANTIATE_TEST_SUITE_P(RowsViolatedBefore, IpmTerminationMm,
                         ::testing::Values("QFORPLAN", "QPILOTNO"));

}  // namespace
}  // namespace fmpc::miqp
