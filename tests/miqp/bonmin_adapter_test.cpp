// Bonmin adapter: closed-form integer optima, infeasible and unbounded cases, and seeded random
// MIQPs / MISOCPs where Bonmin and our branch-and-bound (two independent algorithms) must agree
// with an enumeration of every binary assignment.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fmpc/miqp/bonmin_adapter.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/ipm.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(BonminAdapter, RoundsAScalarQuadraticToTheNearestFeasibleInteger) {
  // min (x - a)² over integers in [-4, 7]: x* = round(a) (a not a half-integer), f* = (x* - a)².
  for (double a : {0.3, -2.7, 5.45, 9.2}) {
    ProblemBuilder b(1);
    b.set_objective(Eigen::MatrixXd::Constant(1, 1, 2.0).sparseView(),
                    Eigen::VectorXd::Constant(1, -2 * a), a * a);
    b.set_bounds(Eigen::VectorXd::Constant(1, -4.0), Eigen::VectorXd::Constant(1, 7.0));
    b.set_integer(0);
    const Problem p = b.build();
    const double xs = std::clamp(std::round(a), -4.0, 7.0);
    const BnbResult r = solve_bonmin(p);
    ASSERT_EQ(r.status, MipStatus::optimal) << to_string(r.status);
    EXPECT_NEAR(r.x[0], xs, 1e-6);
    EXPECT_NEAR(r.objective, (xs - a) * (xs - a), 1e-7);
    EXPECT_LE(r.best_bound, r.objective + 1e-7);
  }
}

TEST(BonminAdapter, KnapsackLikeSocpClosedForm) {
  // min -x1 - x2 - x3 over binaries with ‖(x1, x2, x3)‖ ≤ √2 + 0.1: at most two ones, f* = -2.
  ProblemBuilder b(3);
  b.set_objective(SparseMatrix(3, 3), -Eigen::Vector3d::Ones());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 3);
  A.bottomRows(3) = -Eigen::Matrix3d::Identity();
  Eigen::Vector4d rhs(std::sqrt(2.0) + 0.1, 0, 0, 0);
  b.add_rows(ConeType::second_order, A.sparseView(), rhs);
  b.set_bounds(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  for (int j = 0; j < 3; ++j) b.set_integer(j);
  const Problem p = b.build();
  const BnbResult r = solve_bonmin(p);
  ASSERT_EQ(r.status, MipStatus::optimal) << to_string(r.status);
  EXPECT_NEAR(r.objective, -2.0, 1e-6);
  const BnbResult ours = solve_bnb(p);
  EXPECT_NEAR(ours.objective, -2.0, 1e-6);
}

TEST(BonminAdapter, IntegerInfeasible) {
  // 2y = 1 with y binary; the relaxation is feasible.
  ProblemBuilder b(2);
  b.set_objective(Eigen::MatrixXd::Identity(2, 2).sparseView(), Eigen::Vector2d(1.0, 0.0));
  Eigen::MatrixXd A(1, 2);
  A << 0.0, 2.0;
  b.add_rows(ConeType::zero, A.sparseView(), Eigen::VectorXd::Ones(1));
  b.set_bounds(Eigen::Vector2d(-1, 0), Eigen::Vector2d(1, 1));
  b.set_integer(1);
  const BnbResult r = solve_bonmin(b.build());
  EXPECT_EQ(r.status, MipStatus::infeasible) << to_string(r.status);
  EXPECT_EQ(r.x.size(), 0);
}

TEST(BonminAdapter, InvalidSettingsAndDataThrow) {
  ProblemBuilder b(1);
  b.set_objective(SparseMatrix(1, 1), Eigen::VectorXd::Ones(1));
  b.set_bounds(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1));
  b.set_integer(0);
  BonminSettings s;
  s.rel_gap = -1.0;
  EXPECT_THROW(solve_bonmin(b.build(), s), std::invalid_argument);
  Problem bad = b.build();
  bad.q[0] = std::nan("");
  EXPECT_THROW(solve_bonmin(bad), std::invalid_argument);
}

// Random MIQP / MISOCP in the style of bnb_test.cpp: nc continuous variables in [-5, 5], nb
// binaries (the last ones), random linear rows around a planted point, optional SOC rows.
Problem random_mip(int nc, int nb, int m, bool cones, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int n = nc + nb;
  Eigen::MatrixXd M(nc, nc);
  for (int i = 0; i < M.size(); ++i) M.data()[i] = N(gen);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  P.topLeftCorner(nc, nc) = M.transpose() * M / nc + 0.1 * Eigen::MatrixXd::Identity(nc, nc);
  for (int i = 0; i < nb; ++i) P(nc + i, nc + i) = 0.5 * U(gen);
  Eigen::VectorXd q(n), x0(n);
  for (int i = 0; i < n; ++i) q[i] = 2.0 * N(gen);
  for (int i = 0; i < nc; ++i) x0[i] = 2.0 * (U(gen) - 0.5);
  for (int i = 0; i < nb; ++i) x0[nc + i] = U(gen) < 0.5 ? 0.0 : 1.0;
  ProblemBuilder b(n);
  b.set_objective(P.sparseView(), q);
  Eigen::MatrixXd A(m, n);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = N(gen);
  Eigen::VectorXd rhs = A * x0;
  for (int i = 0; i < m; ++i) rhs[i] += U(gen);
  b.add_rows(ConeType::nonnegative, A.sparseView(), rhs);
  if (cones) {
    const int d = std::min(nc, 3);
    Eigen::VectorXd centre(d), g(nb);
    for (int i = 0; i < d; ++i) centre[i] = N(gen);
    for (int i = 0; i < nb; ++i) g[i] = U(gen);
    const double rho = (x0.head(d) - centre).norm() * (0.6 + 0.3 * U(gen));
    Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(d + 1, n);
    Ac.block(0, nc, 1, nb) = -g.transpose();
    Ac.block(1, 0, d, d) = -Eigen::MatrixXd::Identity(d, d);
    Eigen::VectorXd bc(d + 1);
    bc << rho + g.dot(x0.tail(nb)) + 0.5, -centre;
    b.add_rows(ConeType::second_order, Ac.sparseView(), bc);
  }
  Eigen::VectorXd lb(n), ub(n);
  lb << Eigen::VectorXd::Constant(nc, -5.0), Eigen::VectorXd::Zero(nb);
  ub << Eigen::VectorXd::Constant(nc, 5.0), Eigen::VectorXd::Ones(nb);
  b.set_bounds(lb, ub);
  for (int i = 0; i < nb; ++i) b.set_integer(nc + i);
  return b.build();
}

double enumerate(const Problem& p, int nb) {
  const int n = p.num_vars(), nc = n - nb;
  const Eigen::MatrixXd P(p.P), A(p.A);
  double best = kInf;
  for (long mask = 0; mask < (1L << nb); ++mask) {
    Eigen::VectorXd y(nb);
    for (int i = 0; i < nb; ++i) y[i] = (mask >> i) & 1L ? 1.0 : 0.0;
    Problem c;
    c.P = P.topLeftCorner(nc, nc).sparseView();
    c.q = p.q.head(nc) + P.topRightCorner(nc, nb) * y;
    c.r = p.r + p.q.tail(nb).dot(y) + 0.5 * y.dot(P.bottomRightCorner(nb, nb) * y);
    c.A = A.leftCols(nc).sparseView();
    c.b = p.b - A.rightCols(nb) * y;
    c.cones = p.cones;
    c.lb = p.lb.head(nc);
    c.ub = p.ub.head(nc);
    IpmSettings s;
    s.eps_abs = s.eps_rel = 1e-10;
    const Result r = solve_ipm(c, s);
    if (!has_solution(r.status)) continue;
    Eigen::VectorXd full(n);
    full << r.x, y;
    best = std::min(best, p.objective(full));
  }
  return best;
}

class BonminRandom : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(BonminRandom, AgreesWithEnumerationAndOurBranchAndBound) {
  const bool cones = GetParam() % 2 == 0;
  const Problem p = random_mip(5, 7, 5, cones, 700 + GetParam());
  const double ref = enumerate(p, 7);
  ASSERT_TRUE(std::isfinite(ref));
  const BnbResult bon = solve_bonmin(p);
  const BnbResult ours = solve_bnb(p);
  ASSERT_EQ(bon.status, MipStatus::optimal) << to_string(bon.status);
  ASSERT_EQ(ours.status, MipStatus::optimal) << to_string(ours.status);
  const double tol = 1e-6 * std::max(1.0, std::abs(ref));
  EXPECT_NEAR(bon.objective, ref, tol);
  EXPECT_NEAR(ours.objective, ref, tol);
  EXPECT_LE(bon.best_bound, bon.objective + 1e-9);
  EXPECT_GE(bon.nodes, 0);
  for (int j : p.integer_vars) EXPECT_NEAR(bon.x[j], std::round(bon.x[j]), 1e-6);
  EXPECT_LE(p.constraint_violation(bon.x).scaled, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Seeds, BonminRandom, ::testing::Values(1, 2, 3, 4, 5, 6));

}  // namespace
}  // namespace fmpc::miqp
