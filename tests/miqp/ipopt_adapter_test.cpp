// Tests of the Ipopt peer adapter: closed forms, planted KKT pairs, statuses, KKT conditions of
// the returned (x, y, z) in the convention Px + q + Aᵀz + y = 0, z ∈ K*.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/miqp/test_problems.hpp"

namespace fmpc::miqp {
namespace {

namespace tp = test_problems;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Checks the KKT conditions of (x, y, z) independently of the adapter's own residuals:
/// stationarity, s = b - Ax ∈ K, z ∈ K*, sᵀz = 0 per cone, bound feasibility and
/// complementarity of y.
void expect_kkt(const Problem& p, const Result& res, double tol) {
  const int n = p.num_vars();
  ASSERT_EQ(res.x.size(), n);
  ASSERT_EQ(res.y.size(), n);
  ASSERT_EQ(res.z.size(), p.num_rows());
  const Eigen::VectorXd stat =
      Eigen::VectorXd(p.P * res.x) + p.q + Eigen::VectorXd(p.A.transpose() * res.z) + res.y;
  if (n > 0) {
    EXPECT_LT(stat.cwiseAbs().maxCoeff(), tol) << "stationarity";
  }
  const Eigen::VectorXd s = p.b - p.A * res.x;
  int row = 0;
  for (const Cone& c : p.cones) {
    const Eigen::VectorXd sk = s.segment(row, c.dim);
    const Eigen::VectorXd zk = res.z.segment(row, c.dim);
    switch (c.type) {
      case ConeType::zero:
        EXPECT_LT(sk.cwiseAbs().maxCoeff(), tol) << "equality row " << row;
        break;
      case ConeType::nonnegative:
        EXPECT_GT(sk.minCoeff(), -tol) << "s in R+ at row " << row;
        EXPECT_GT(zk.minCoeff(), -tol) << "z in R+ at row " << row;
        EXPECT_LT(sk.cwiseProduct(zk).cwiseAbs().maxCoeff(), tol) << "complementarity " << row;
        break;
      case ConeType::second_order:
        EXPECT_GT(sk[0] - sk.tail(c.dim - 1).norm(), -tol) << "s in SOC at row " << row;
        EXPECT_GT(zk[0] - zk.tail(c.dim - 1).norm(), -tol) << "z in SOC at row " << row;
        EXPECT_LT(std::abs(sk.dot(zk)), tol) << "complementarity of cone at row " << row;
        break;
    }
    row += c.dim;
  }
  if (p.lb.size() == n) {
    for (int j = 0; j < n; ++j) {
      EXPECT_GT(res.x[j], p.lb[j] - tol);
      EXPECT_LT(res.x[j], p.ub[j] + tol);
      // y_j > 0 only at the upper bound, < 0 only at the lower bound.
      if (res.y[j] > tol) {
        EXPECT_LT(std::abs(res.x[j] - p.ub[j]) * res.y[j], tol) << j;
      }
      if (res.y[j] < -tol) {
        EXPECT_LT(std::abs(res.x[j] - p.lb[j]) * -res.y[j], tol) << j;
      }
    }
  } else {
    EXPECT_LT(res.y.lpNorm<Eigen::Infinity>(), tol);
  }
}

TEST(IpoptAdapter, BoxProjectionAsBoundsIsTheClamp) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const tp::ClosedForm cf = tp::box_projection(8, false, seed);
    const Result res = solve_ipopt(cf.problem);
    ASSERT_EQ(res.status, Status::solved) << seed;
    EXPECT_LT((res.x - cf.x).lpNorm<Eigen::Infinity>(), 1e-7) << seed;
    EXPECT_NEAR(res.info.objective, cf.objective, 1e-7) << seed;
    expect_kkt(cf.problem, res, 1e-7);
  }
}

TEST(IpoptAdapter, BoxProjectionAsRowsIsTheClamp) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const tp::ClosedForm cf = tp::box_projection(8, true, seed);
    const Result res = solve_ipopt(cf.problem);
    ASSERT_EQ(res.status, Status::solved) << seed;
    EXPECT_LT((res.x - cf.x).lpNorm<Eigen::Infinity>(), 1e-7) << seed;
    EXPECT_NEAR(res.info.objective, cf.objective, 1e-7) << seed;
    expect_kkt(cf.problem, res, 1e-7);
  }
}

TEST(IpoptAdapter, BallProjectionFromOutsideIsRadial) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const tp::ClosedForm cf = tp::ball_projection(6, true, seed);
    const Result res = solve_ipopt(cf.problem);
    ASSERT_EQ(res.status, Status::solved) << seed;
    EXPECT_LT((res.x - cf.x).lpNorm<Eigen::Infinity>(), 1e-7) << seed;
    EXPECT_NEAR(res.info.objective, cf.objective, 1e-7) << seed;
    expect_kkt(cf.problem, res, 1e-7);
    // The cone is active: its dual is a nonzero boundary point of K*.
    EXPECT_GT(res.z[0], 1e-3);
  }
}

TEST(IpoptAdapter, BallProjectionFromInsideIsThePoint) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const tp::ClosedForm cf = tp::ball_projection(6, false, seed);
    const Result res = solve_ipopt(cf.problem);
    ASSERT_EQ(res.status, Status::solved) << seed;
    EXPECT_LT((res.x - cf.x).lpNorm<Eigen::Infinity>(), 1e-7) << seed;
    EXPECT_LT(res.z.lpNorm<Eigen::Infinity>(), 1e-7) << seed;  // inactive cone
  }
}

// minimize ½‖x‖² + t s.t. ‖x - c‖ ≤ t, i.e. min ½‖x‖² + ‖x - c‖. On the segment
// x = c - ρc/‖c‖ the objective is ½(‖c‖ - ρ)² + ρ, least at ρ = ‖c‖ - 1: x = c/‖c‖, t = ‖c‖ - 1,
// objective ½ + ‖c‖ - 1 when ‖c‖ > 1; x = c with t = 0, the cone's apex, when ‖c‖ ≤ 1
// (objective ½‖c‖²).
Problem distance_epigraph(const Eigen::VectorXd& c) {
  const int k = static_cast<int>(c.size());
  Problem p;
  std::vector<Triplet> pt, at;
  for (int j = 1; j <= k; ++j) pt.emplace_back(j, j, 1.0);
  p.P = SparseMatrix(k + 1, k + 1);
  p.P.setFromTriplets(pt.begin(), pt.end());
  p.q = Eigen::VectorXd::Zero(k + 1);
  p.q[0] = 1.0;
  // (t, x - c) = b - A v with v = (t, x): A = -I, b = (0, -c).
  for (int j = 0; j <= k; ++j) at.emplace_back(j, j, -1.0);
  p.A = SparseMatrix(k + 1, k + 1);
  p.A.setFromTriplets(at.begin(), at.end());
  p.b = Eigen::VectorXd::Zero(k + 1);
  p.b.tail(k) = -c;
  p.cones.push_back({ConeType::second_order, k + 1});
  return p;
}

TEST(IpoptAdapter, DistanceEpigraphAwayFromTheApex) {
  const Eigen::VectorXd c = Eigen::Vector3d(1.5, -2.0, 0.5);
  const Result res = solve_ipopt(distance_epigraph(c));
  ASSERT_EQ(res.status, Status::solved);
  const double nc = c.norm();
  EXPECT_LT((res.x.tail(3) - c / nc).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_NEAR(res.x[0], nc - 1.0, 1e-7);
  EXPECT_NEAR(res.info.objective, 0.5 + nc - 1.0, 1e-7);
  expect_kkt(distance_epigraph(c), res, 1e-7);
}

TEST(IpoptAdapter, DistanceEpigraphAtTheApex) {
  // The squared cone constraint has a zero gradient at the apex (no LICQ), so Ipopt converges
  // slowly there; the adapter must still land on the closed form to about 1e-6.
  const Eigen::VectorXd c = Eigen::Vector3d(0.3, -0.4, 0.2);
  const Result res = solve_ipopt(distance_epigraph(c));
  ASSERT_TRUE(has_solution(res.status)) << to_string(res.status);
  EXPECT_LT((res.x.tail(3) - c).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_NEAR(res.x[0], 0.0, 1e-6);
  EXPECT_NEAR(res.info.objective, 0.5 * c.squaredNorm(), 1e-6);
}

TEST(IpoptAdapter, EqualityQpMatchesTheLinearKktSystem) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Problem p = tp::random_strictly_convex_qp({.n = 12, .m_eq = 5, .m_in = 0}, seed);
    // [P Aᵀ; A 0] [x; z] = [-q; b].
    const int n = p.num_vars(), m = p.num_rows();
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
    K.topLeftCorner(n, n) = Eigen::MatrixXd(p.P);
    K.topRightCorner(n, m) = Eigen::MatrixXd(p.A).transpose();
    K.bottomLeftCorner(m, n) = Eigen::MatrixXd(p.A);
    Eigen::VectorXd rhs(n + m);
    rhs << -p.q, p.b;
    const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
    const Result res = solve_ipopt(p);
    ASSERT_EQ(res.status, Status::solved) << seed;
    EXPECT_LT((res.x - sol.head(n)).lpNorm<Eigen::Infinity>(), 1e-7) << seed;
    EXPECT_LT((res.z - sol.tail(m)).lpNorm<Eigen::Infinity>(), 1e-7) << seed;
  }
}

TEST(IpoptAdapter, PlantedQpWithBoundsRecoversThePrimalDualPair) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    tp::PlantedSolution sol;
    const Problem p = tp::random_strictly_convex_qp(
        {.n = 15, .m_eq = 3, .m_in = 12, .bounds = true, .density = 0.4}, seed, &sol);
    const Result res = solve_ipopt(p);
    ASSERT_EQ(res.status, Status::solved) << seed;
    // At tol 1e-8 Ipopt stops with μ ~ 1e-9; through the active constraints' conditioning
    // that moves x by up to ~1e-6 (the duals by more), hence 1e-5 on x and KKT checks on z, y.
    EXPECT_LT((res.x - sol.x).lpNorm<Eigen::Infinity>(), 1e-5) << seed;
    EXPECT_NEAR(res.info.objective, sol.objective, 1e-7 * std::max(1.0, std::abs(sol.objective)));
    expect_kkt(p, res, 1e-6);
    EXPECT_LT(res.info.primal_residual, 1e-7);
    EXPECT_LT(res.info.dual_residual, 1e-6);
    EXPECT_LT(res.info.duality_gap, 1e-6 * std::max(1.0, std::abs(sol.objective)));
    EXPECT_GT(res.info.iterations, 0);
  }
}

TEST(IpoptAdapter, PlantedLpReachesTheOptimalValue) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    tp::PlantedSolution sol;
    const Problem p = tp::random_lp({.n = 10, .m_eq = 2, .m_in = 15, .bounds = true}, seed, &sol);
    const Result res = solve_ipopt(p);
    ASSERT_EQ(res.status, Status::solved) << seed;
    EXPECT_NEAR(res.info.objective, sol.objective, 1e-6 * std::max(1.0, std::abs(sol.objective)));
    expect_kkt(p, res, 1e-6);
  }
}

TEST(IpoptAdapter, PlantedSocpRecoversThePrimalSolution) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    tp::PlantedSolution sol;
    const Problem p =
        tp::random_socp({.n = 14, .m_eq = 2, .m_in = 5, .soc_dims = {3, 4, 5}}, seed, &sol);
    const Result res = solve_ipopt(p);
    ASSERT_EQ(res.status, Status::solved) << seed;
    EXPECT_LT((res.x - sol.x).lpNorm<Eigen::Infinity>(), 1e-5) << seed;
    EXPECT_NEAR(res.info.objective, sol.objective, 1e-7 * std::max(1.0, std::abs(sol.objective)));
    expect_kkt(p, res, 1e-6);
  }
}

TEST(IpoptAdapter, LinearSocpReachesTheOptimalValue) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    tp::PlantedSolution sol;
    const Problem p = tp::random_socp(
        {.n = 10, .m_eq = 1, .m_in = 4, .soc_dims = {3, 3}, .strictly_convex = false}, seed, &sol);
    const Result res = solve_ipopt(p);
    ASSERT_EQ(res.status, Status::solved) << seed;
    EXPECT_NEAR(res.info.objective, sol.objective, 1e-6 * std::max(1.0, std::abs(sol.objective)));
    expect_kkt(p, res, 1e-6);
  }
}

TEST(IpoptAdapter, FixedVariableGetsItsBoundMultiplier) {
  tp::ClosedForm cf = tp::box_projection(5, false, 3);
  // Pin x_2 at a value away from c_2: its multiplier is what stationarity needs, w(x - c).
  cf.problem.lb[2] = cf.problem.ub[2] = 0.7;
  const Result res = solve_ipopt(cf.problem);
  ASSERT_EQ(res.status, Status::solved);
  EXPECT_NEAR(res.x[2], 0.7, 1e-12);
  const double w = cf.problem.P.coeff(2, 2);
  const double c = -cf.problem.q[2] / w;
  EXPECT_NEAR(res.y[2], -w * (0.7 - c), 1e-7);
  expect_kkt(cf.problem, res, 1e-7);
}

TEST(IpoptAdapter, ContradictoryRowsArePrimalInfeasible) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Problem p = tp::primal_infeasible_qp(8, 6, seed);
    EXPECT_EQ(solve_ipopt(p).status, Status::primal_infeasible) << seed;
  }
}

/// x of a dual_infeasible result is a recession direction: Px = 0, qᵀx < 0, Ax ≤ 0 (the
/// generator's rows are all nonnegative-cone rows).
void expect_unbounded_direction(const Problem& p, const Result& res) {
  ASSERT_EQ(res.status, Status::dual_infeasible) << to_string(res.status);
  EXPECT_NEAR(res.x.norm(), 1.0, 1e-12);
  EXPECT_LT(Eigen::VectorXd(p.P * res.x).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_LT(p.q.dot(res.x), -1e-3);
  EXPECT_LT(Eigen::VectorXd(p.A * res.x).maxCoeff(), 1e-4);
}

TEST(IpoptAdapter, UnboundedLpIsDualInfeasibleWithADirection) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Problem p = tp::dual_infeasible_qp(6, 8, true, seed);
    expect_unbounded_direction(p, solve_ipopt(p));
  }
}

TEST(IpoptAdapter, UnboundedQpIsDualInfeasibleWithADirection) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Problem p = tp::dual_infeasible_qp(6, 8, false, seed);
    expect_unbounded_direction(p, solve_ipopt(p));
  }
}

TEST(IpoptAdapter, IterationLimitIsReported) {
  const Problem p = tp::random_socp({.n = 14, .m_eq = 2, .m_in = 5, .soc_dims = {3, 4, 5}}, 4);
  IpoptSettings s;
  s.max_iterations = 2;
  const Result res = solve_ipopt(p, s);
  EXPECT_EQ(res.status, Status::max_iterations);
  EXPECT_EQ(res.info.iterations, 2);
}

TEST(IpoptAdapter, TimeLimitIsReported) {
  const Problem p = tp::random_strictly_convex_qp({.n = 60, .m_eq = 5, .m_in = 80}, 5);
  IpoptSettings s;
  s.time_limit_s = 1e-7;  // below the cost of one iteration
  EXPECT_EQ(solve_ipopt(p, s).status, Status::time_limit);
}

TEST(IpoptAdapter, RepeatedSolvesAreIdentical) {
  // No state survives a call: A, B, A gives the same A bit for bit.
  const Problem a = tp::random_socp({}, 7);
  const Problem b = tp::random_strictly_convex_qp({.bounds = true}, 8);
  const Result first = solve_ipopt(a);
  const Result other = solve_ipopt(b);
  const Result again = solve_ipopt(a);
  ASSERT_EQ(first.status, Status::solved);
  ASSERT_EQ(other.status, Status::solved);
  EXPECT_EQ(first.x, again.x);
  EXPECT_EQ(first.z, again.z);
  EXPECT_EQ(first.info.iterations, again.info.iterations);
}

TEST(IpoptAdapter, InvalidDataAndSettingsAreRefused) {
  Problem p = tp::box_projection(3, false, 1).problem;
  IpoptSettings bad;
  bad.tol = -1.0;
  EXPECT_THROW(solve_ipopt(p, bad), std::invalid_argument);
  bad = {};
  bad.print_level = 13;
  EXPECT_THROW(solve_ipopt(p, bad), std::invalid_argument);
  p.q[1] = std::nan("");
  EXPECT_THROW(solve_ipopt(p), std::invalid_argument);
}

TEST(IpoptAdapter, InvalidLinearSolverIsANumericalError) {
  const Problem p = tp::box_projection(3, false, 1).problem;
  IpoptSettings s;
  s.linear_solver = "ma27";  // not built into Debian's Ipopt
  EXPECT_EQ(solve_ipopt(p, s).status, Status::numerical_error);
}

TEST(IpoptAdapter, ProblemWithoutVariablesChecksTheConstantRows) {
  Problem p;
  p.P = SparseMatrix(0, 0);
  p.q.resize(0);
  p.A = SparseMatrix(2, 0);
  p.b = Eigen::Vector2d(1.0, -1.0);
  p.cones.push_back({ConeType::nonnegative, 2});
  p.r = 3.0;
  EXPECT_EQ(solve_ipopt(p).status, Status::primal_infeasible);
  p.b[1] = 0.5;
  const Result res = solve_ipopt(p);
  EXPECT_EQ(res.status, Status::solved);
  EXPECT_EQ(res.info.objective, 3.0);
}

TEST(IpoptAdapter, InfiniteBoundsAreIgnored) {
  tp::ClosedForm cf = tp::box_projection(4, false, 2);
  cf.problem.lb.setConstant(-kInf);
  cf.problem.ub.setConstant(kInf);
  const Result res = solve_ipopt(cf.problem);
  ASSERT_EQ(res.status, Status::solved);
  // Unconstrained weighted projection: x = c = -q / w.
  const Eigen::VectorXd c = -cf.problem.q.cwiseQuotient(Eigen::VectorXd(cf.problem.P.diagonal()));
  EXPECT_LT((res.x - c).lpNorm<Eigen::Infinity>(), 1e-8);
}

}  // namespace
}  // namespace fmpc::miqp
