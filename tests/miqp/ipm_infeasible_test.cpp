// Interior point on infeasible and unbounded problems: the status and the returned certificate,
// verified here (primal: Aᵀz + y = 0, bᵀz + bound terms < 0, z ∈ K*; dual: Px = 0, qᵀx < 0,
// -Ax ∈ K and the bounds' recession directions).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fmpc/miqp/ipm.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Gen {
  std::mt19937 rng;
  explicit Gen(unsigned seed) : rng(seed) {}
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(rng); }
  Eigen::VectorXd vector(int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = normal();
    return v;
  }
  Eigen::MatrixXd matrix(int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i) {
      for (int j = 0; j < c; ++j) M(i, j) = normal();
    }
    return M;
  }
};

double soc_margin(const Eigen::VectorXd& v) { return v[0] - v.tail(v.size() - 1).norm(); }

/// z ∈ K* block by block (zero cone: any z).
void expect_dual_cone(const DenseProblem& d, const Eigen::VectorXd& z, double tol) {
  int off = 0;
  for (const Cone& c : d.cones) {
    if (c.type == ConeType::nonnegative) {
      EXPECT_GE(z.segment(off, c.dim).minCoeff(), -tol);
    }
    if (c.type == ConeType::second_order) {
      EXPECT_GE(soc_margin(z.segment(off, c.dim)), -tol);
    }
    off += c.dim;
  }
}

/// Primal certificate with bounds: y = z_ub - z_lb, z_ub, z_lb ≥ 0. For the tests' problems
/// each variable has at most one finite bound side, so the split is read from the sign of y.
void expect_primal_certificate(const DenseProblem& d, const Result& res, double tol) {
  ASSERT_EQ(res.status, Status::primal_infeasible);
  const int n = static_cast<int>(d.q.size());
  Eigen::VectorXd aty = d.A.transpose() * res.z + res.y;
  EXPECT_LE(aty.lpNorm<Eigen::Infinity>(), tol);
  double bound_terms = 0.0;
  for (int i = 0; i < n; ++i) {
    const bool has_ub = d.ub.size() && std::isfinite(d.ub[i]);
    const bool has_lb = d.lb.size() && std::isfinite(d.lb[i]);
    // y = z_ub - z_lb: without a finite upper bound y ≤ 0, without a finite lower bound y ≥ 0.
    if (!has_ub) {
      EXPECT_LE(res.y[i], tol);
    }
    if (!has_lb) {
      EXPECT_GE(res.y[i], -tol);
    }
    if (res.y[i] > 0 && has_ub) bound_terms += d.ub[i] * res.y[i];
    if (res.y[i] < 0 && has_lb) bound_terms += d.lb[i] * res.y[i];
  }
  const double btz = d.b.dot(res.z) + bound_terms;
  EXPECT_LT(btz, -0.5);  // normalized to -1 (result.hpp / docs/miqp_ipm.md)
  EXPECT_NEAR(btz, -1.0, 1e-6);
  expect_dual_cone(d, res.z, tol);
}

void expect_dual_certificate(const DenseProblem& d, const Result& res, double tol) {
  ASSERT_EQ(res.status, Status::dual_infeasible);
  const Eigen::VectorXd& x = res.x;
  EXPECT_LE((d.P * x).lpNorm<Eigen::Infinity>(), tol);
  EXPECT_NEAR(d.q.dot(x), -1.0, 1e-6);  // normalized to qᵀx = -1
  // -Ax ∈ K: block by block.
  const Eigen::VectorXd s = -(d.A * x);
  int off = 0;
  for (const Cone& c : d.cones) {
    const Eigen::VectorXd sb = s.segment(off, c.dim);
    if (c.type == ConeType::zero) {
      EXPECT_LE(sb.lpNorm<Eigen::Infinity>(), tol);
    }
    if (c.type == ConeType::nonnegative) {
      EXPECT_GE(sb.minCoeff(), -tol);
    }
    if (c.type == ConeType::second_order) {
      EXPECT_GE(soc_margin(sb), -tol);
    }
    off += c.dim;
  }
  for (int i = 0; i < x.size(); ++i) {
    if (d.ub.size() && std::isfinite(d.ub[i])) {
      EXPECT_LE(x[i], tol);
    }
    if (d.lb.size() && std::isfinite(d.lb[i])) {
      EXPECT_GE(x[i], -tol);
    }
  }
}

TEST(IpmInfeasible, NonnegativeVariablesWithNegativeSumArePrimalInfeasible) {
  // x ≥ 0 (bounds), Σx ≤ -1, plus random consistent inequalities.
  Gen g(3);
  const int n = 6, k = 5;
  DenseProblem d;
  const Eigen::MatrixXd L = g.matrix(n, n);
  d.P = L * L.transpose();
  d.q = g.vector(n);
  d.A.resize(k + 1, n);
  d.A.topRows(k) = g.matrix(k, n);
  d.A.row(k).setOnes();
  d.b.resize(k + 1);
  d.b.head(k) = g.vector(k).cwiseAbs();
  d.b[k] = -1.0;
  d.cones = {{ConeType::nonnegative, k + 1}};
  d.lb = Eigen::VectorXd::Zero(n);
  d.ub = Eigen::VectorXd::Constant(n, kInf);
  for (KktBackend kb : {KktBackend::dense, KktBackend::sparse}) {
    IpmSettings s;
    s.kkt = kb;
    const Result res = solve_ipm(d.to_sparse(), s);
    expect_primal_certificate(d, res, 1e-6);
  }
}

TEST(IpmInfeasible, DisjointBallAndHalfspaceArePrimalInfeasible) {
  // ‖x‖ ≤ 1 (SOC) and x_0 ≥ 2, with an equality row on x_1.
  const int n = 3;
  DenseProblem d;
  d.P = Eigen::MatrixXd::Identity(n, n);
  d.q = Eigen::VectorXd::Ones(n);
  d.A = Eigen::MatrixXd::Zero(2 + n + 1, n);
  d.b = Eigen::VectorXd::Zero(2 + n + 1);
  d.A(0, 1) = 1.0;  // x_1 = 0.1
  d.b[0] = 0.1;
  d.A(1, 0) = -1.0;  // -x_0 ≤ -2
  d.b[1] = -2.0;
  d.b[2] = 1.0;  // (1, x) ∈ SOC: rows b - Ax = (1, x)
  d.A.bottomRows(n) = -Eigen::MatrixXd::Identity(n, n);
  d.cones = {{ConeType::zero, 1}, {ConeType::nonnegative, 1}, {ConeType::second_order, n + 1}};
  const Result res = solve_ipm(d.to_sparse());
  expect_primal_certificate(d, res, 1e-6);
}

TEST(IpmInfeasible, LpWithRecessionDirectionIsDualInfeasible) {
  // min -x_0 - x_1 s.t. x_0 - x_1 ≤ 1, -x ≤ 0 (rows), x_2 ∈ [-1, 1].
  DenseProblem d;
  d.P = Eigen::MatrixXd::Zero(3, 3);
  d.q = Eigen::Vector3d(-1.0, -1.0, 0.5);
  d.A.resize(3, 3);
  d.A << 1, -1, 0, -1, 0, 0, 0, -1, 0;
  d.b = Eigen::Vector3d(1.0, 0.0, 0.0);
  d.cones = {{ConeType::nonnegative, 3}};
  d.lb = Eigen::Vector3d(-kInf, -kInf, -1.0);
  d.ub = Eigen::Vector3d(kInf, kInf, 1.0);
  for (KktBackend kb : {KktBackend::dense, KktBackend::sparse}) {
    IpmSettings s;
    s.kkt = kb;
    expect_dual_certificate(d, solve_ipm(d.to_sparse(), s), 1e-6);
  }
}

TEST(IpmInfeasible, RandomQpWithSingularPAndOpenDirectionIsDualInfeasible) {
  // P = BBᵀ of rank n - 2, a null direction v of P, rows flipped so that A v ≤ 0 (v is a
  // recession direction of the feasible set), q = P w - v so that qᵀv = -‖v‖² < 0.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Gen g(seed);
    const int n = 8, k = 10;
    const Eigen::MatrixXd B = g.matrix(n, n - 2);
    DenseProblem d;
    d.P = B * B.transpose();
    Eigen::FullPivLU<Eigen::MatrixXd> lu(B.transpose());
    const Eigen::VectorXd v = lu.kernel().col(0).normalized();
    d.q = d.P * g.vector(n) - v;
    d.A = g.matrix(k, n);
    for (int i = 0; i < k; ++i) {
      if (d.A.row(i).dot(v) > 0) d.A.row(i) *= -1.0;
    }
    d.b = d.A * g.vector(n) + Eigen::VectorXd::Ones(k);
    d.cones = {{ConeType::nonnegative, k}};
    SCOPED_TRACE(seed);
    expect_dual_certificate(d, solve_ipm(d.to_sparse()), 1e-6);
  }
}

TEST(IpmInfeasible, UnconstrainedLinearObjectiveIsDualInfeasible) {
  DenseProblem d;
  d.P = Eigen::MatrixXd::Zero(3, 3);
  d.q = Eigen::Vector3d(1.0, -2.0, 0.0);
  d.A.resize(0, 3);
  d.b.resize(0);
  expect_dual_certificate(d, solve_ipm(d.to_sparse()), 1e-6);
}

TEST(IpmInfeasible, ZeroObjectiveWithoutConstraintsIsSolvedAtZero) {
  DenseProblem d;
  d.P = Eigen::MatrixXd::Zero(3, 3);
  d.q = Eigen::VectorXd::Zero(3);
  d.r = 2.5;
  d.A.resize(0, 3);
  d.b.resize(0);
  const Result res = solve_ipm(d.to_sparse());
  ASSERT_EQ(res.status, Status::solved);
  EXPECT_NEAR(res.info.objective, 2.5, 1e-12);
}

TEST(IpmInfeasible, FeasibleProblemIsNotFlagged) {
  // The same data as the infeasible sum test with Σx ≤ +1 is feasible and bounded.
  Gen g(3);
  const int n = 6, k = 5;
  DenseProblem d;
  const Eigen::MatrixXd L = g.matrix(n, n);
  d.P = L * L.transpose();
  d.q = g.vector(n);
  d.A.resize(k + 1, n);
  d.A.topRows(k) = g.matrix(k, n);
  d.A.row(k).setOnes();
  d.b.resize(k + 1);
  d.b.head(k) = g.vector(k).cwiseAbs();
  d.b[k] = 1.0;
  d.cones = {{ConeType::nonnegative, k + 1}};
  d.lb = Eigen::VectorXd::Zero(n);
  d.ub = Eigen::VectorXd::Constant(n, kInf);
  const Result res = solve_ipm(d.to_sparse());
  ASSERT_EQ(res.status, Status::solved);
  EXPECT_GE(res.x.minCoeff(), -1e-8);
  EXPECT_LE(res.x.sum(), 1.0 + 1e-8);
}

}  // namespace
}  // namespace fmpc::miqp
