// Branch-and-bound: optima checked against an independent enumeration of every binary
// assignment (each assignment's convex problem solved with the binaries substituted out),
// infeasible and unbounded cases, presolve, SOS1 branching, determinism, warm incumbents.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/ipm.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Enumerated {
  double objective = kInf;
  Eigen::VectorXd x;
  long feasible_assignments = 0;
};

// Reference: every assignment of the binaries (the last nb variables), the continuous part
// optimized by the interior point with the binaries substituted (b - A_B y, q + P_CB y, ...).
Enumerated enumerate(const Problem& p, int nb) {
  const int n = p.num_vars(), nc = n - nb;
  Enumerated best;
  for (long mask = 0; mask < (1L << nb); ++mask) {
    Eigen::VectorXd y(nb);
    for (int i = 0; i < nb; ++i) y[i] = (mask >> i) & 1L ? 1.0 : 0.0;
    Eigen::VectorXd full = Eigen::VectorXd::Zero(n);
    full.tail(nb) = y;
    Problem c;
    const Eigen::MatrixXd P = Eigen::MatrixXd(p.P);
    const Eigen::MatrixXd A = Eigen::MatrixXd(p.A);
    c.P = P.topLeftCorner(nc, nc).sparseView();
    c.q = p.q.head(nc) + P.topRightCorner(nc, nb) * y;
    c.r = p.r + p.q.tail(nb).dot(y) + 0.5 * y.dot(P.bottomRightCorner(nb, nb) * y);
    c.A = A.leftCols(nc).sparseView();
    c.b = p.b - A.rightCols(nb) * y;
    c.cones = p.cones;
    if (p.lb.size()) c.lb = p.lb.head(nc);
    if (p.ub.size()) c.ub = p.ub.head(nc);
    const Result r = solve_ipm(c);
    if (!has_solution(r.status)) continue;
    ++best.feasible_assignments;
    full.head(nc) = r.x;
    const double obj = p.objective(full);
    if (obj < best.objective) {
      best.objective = obj;
      best.x = full;
    }
  }
  return best;
}

// Continuous variables (the first nc) in [-5, 5], the last nb binary.
void set_box_and_binaries(ProblemBuilder& b, int nc, int nb) {
  Eigen::VectorXd lb(nc + nb), ub(nc + nb);
  lb << Eigen::VectorXd::Constant(nc, -5.0), Eigen::VectorXd::Zero(nb);
  ub << Eigen::VectorXd::Constant(nc, 5.0), Eigen::VectorXd::Ones(nb);
  b.set_bounds(lb, ub);
  for (int i = 0; i < nb; ++i) b.set_integer(nc + i);
}

// Random MIQP / MISOCP: nc continuous variables in [-5, 5] (strictly convex there), nb
// binaries (last), m random linear rows, big-M rows x_i <= 1 + M (1 - y_i), and optionally SOC
// rows ‖x_S - c‖ <= ρ + g y with a planted feasible point.
Problem random_mip(int nc, int nb, int m, bool with_cones, std::uint64_t seed, double big_m = 0) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int n = nc + nb;
  Eigen::MatrixXd M(nc, nc);
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j < nc; ++j) M(i, j) = N(gen);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  P.topLeftCorner(nc, nc) = M.transpose() * M / nc + 0.1 * Eigen::MatrixXd::Identity(nc, nc);
  for (int i = 0; i < nb; ++i) P(nc + i, nc + i) = 0.5 * U(gen);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = 2.0 * N(gen);
  Eigen::VectorXd x0(n);
  for (int i = 0; i < nc; ++i) x0[i] = 2.0 * (U(gen) - 0.5);
  for (int i = 0; i < nb; ++i) x0[nc + i] = U(gen) < 0.5 ? 0.0 : 1.0;

  ProblemBuilder b(n);
  b.set_objective(P.sparseView(), q);
  Eigen::MatrixXd A(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = N(gen);
  Eigen::VectorXd rhs = A * x0;
  for (int i = 0; i < m; ++i) rhs[i] += U(gen);
  b.add_rows(ConeType::nonnegative, A.sparseView(), rhs);
  if (big_m > 0) {
    // x_i - 1 <= M (1 - y_i)  ⇔  x_i + M y_i <= 1 + M, for i < min(nc, nb).
    const int k = std::min(nc, nb);
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(k, n);
    Eigen::VectorXd bb(k);
    for (int i = 0; i < k; ++i) {
      B(i, i) = 1.0;
      B(i, nc + i) = big_m;
      bb[i] = std::max(1.0, x0[i] + big_m * x0[nc + i]) + big_m;
    }
    b.add_rows(ConeType::nonnegative, B.sparseView(), bb);
  }
  if (with_cones) {
    for (int c = 0; c < 2; ++c) {
      const int d = std::min(nc, 3);
      Eigen::VectorXd centre(d);
      for (int i = 0; i < d; ++i) centre[i] = N(gen);
      Eigen::VectorXd g(nb);
      for (int i = 0; i < nb; ++i) g[i] = U(gen);
      const double rho = (x0.head(d) - centre).norm() * (0.6 + 0.3 * U(gen));
      // s = (ρ + gᵀy, x_S - c) = b - A x  with  b = (ρ, -c), A = [0 -g; -I 0].
      Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(d + 1, n);
      Ac.block(0, nc, 1, nb) = -g.transpose();
      Ac.block(1, c % std::max(1, nc - d + 1), d, d) = -Eigen::MatrixXd::Identity(d, d);
      Eigen::VectorXd bc(d + 1);
      bc << rho + g.dot(x0.tail(nb)) + 0.5, -centre;
      b.add_rows(ConeType::second_order, Ac.sparseView(), bc);
    }
  }
  set_box_and_binaries(b, nc, nb);
  return b.build();
}

void expect_matches_enumeration(const Problem& p, int nb, const BnbSettings& s = {}) {
  const Enumerated ref = enumerate(p, nb);
  ASSERT_GT(ref.feasible_assignments, 0);
  const BnbResult r = solve_bnb(p, s);
  ASSERT_EQ(r.status, MipStatus::optimal) << to_string(r.status);
  EXPECT_NEAR(r.objective, ref.objective, 1e-6 * std::max(1.0, std::abs(ref.objective)));
  EXPECT_LE(r.best_bound, r.objective + 1e-9);
  EXPECT_LE(r.gap, s.rel_gap + 1e-12);
  for (int j : p.integer_vars) EXPECT_EQ(r.x[j], std::round(r.x[j]));
  EXPECT_LE(p.constraint_violation(r.x).scaled, 1e-6);
  EXPECT_NEAR(p.objective(r.x), r.objective, 1e-9 * std::max(1.0, std::abs(r.objective)));
}

class RandomMiqp : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(RandomMiqp, MatchesEnumerationWithPseudocosts) {
  expect_matches_enumeration(random_mip(6, 8, 6, false, GetParam()), 8);
}

TEST_P(RandomMiqp, MatchesEnumerationWithMostFractionalBranching) {
  BnbSettings s;
  s.branching = Branching::most_fractional;
  expect_matches_enumeration(random_mip(5, 7, 5, false, 100 + GetParam()), 7, s);
}

TEST_P(RandomMiqp, MisocpMatchesEnumeration) {
  expect_matches_enumeration(random_mip(5, 8, 4, true, 200 + GetParam()), 8);
}

TEST_P(RandomMiqp, BigMRowsAreTightenedWithoutLosingTheOptimum) {
  const Problem p = random_mip(6, 6, 4, false, 300 + GetParam(), 1e3);
  BnbSettings s;
  const BnbResult r = solve_bnb(p, s);
  EXPECT_GT(r.presolve.coefficients_tightened, 0);
  expect_matches_enumeration(p, 6, s);
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomMiqp, ::testing::Values(1, 2, 3, 4, 5));

// A purely relative gap (gap_floor 0, gap_includes_constant): on objectives scaled by 1e-3
// plus a constant of 0.05 (where the default gap, relative to max(1, |f - r|), is absolute)
// the search stops within 1e-6 of the objective itself, the optimum is the enumeration's to
// that relative accuracy, and the reported gap is measured against |f|.
TEST(BranchAndBound, PurelyRelativeGapHoldsOnSmallObjectives) {
  for (std::uint64_t seed : {3u, 4u, 5u}) {
    Problem p = random_mip(5, 6, 5, false, seed);
    p.P *= 1e-3;
    p.q *= 1e-3;
    p.r = 0.05;  // a constant that is part of the cost: objectives about 0.05, below 1
    const Enumerated ref = enumerate(p, 6);
    ASSERT_GT(ref.feasible_assignments, 0);
    BnbSettings s;
    s.gap_floor = 0.0;
    s.gap_includes_constant = true;
    const BnbResult r = solve_bnb(p, s);
    ASSERT_EQ(r.status, MipStatus::optimal) << seed;
    EXPECT_NEAR(r.objective, ref.objective, 2e-6 * std::abs(ref.objective)) << seed;
    EXPECT_LE(r.objective - r.best_bound,
              std::max(s.abs_gap, s.rel_gap * std::abs(r.objective)) + 1e-15)
        << seed;
    EXPECT_NEAR(r.gap, (r.objective - r.best_bound) / std::abs(r.objective), 1e-12) << seed;
  }
  BnbSettings bad;
  bad.gap_floor = -1.0;
  EXPECT_THROW(solve_bnb(random_mip(3, 3, 3, false, 1), bad), std::invalid_argument);
}

TEST(BranchAndBound, FourteenBinariesMatchEnumeration) {
  expect_matches_enumeration(random_mip(4, 14, 6, false, 77), 14);
}

TEST(BranchAndBound, IntegerInfeasibleButRelaxationFeasible) {
  // 2y = 1 with y binary: the relaxation has y = 1/2, no integer point exists.
  ProblemBuilder b(2);
  b.set_objective(Eigen::MatrixXd::Identity(2, 2).sparseView(), Eigen::Vector2d(1.0, 0.0));
  Eigen::MatrixXd A(1, 2);
  A << 0.0, 2.0;
  b.add_rows(ConeType::zero, A.sparseView(), Eigen::VectorXd::Ones(1));
  b.set_bounds(Eigen::Vector2d(-1, 0), Eigen::Vector2d(1, 1));
  b.set_integer(1);
  BnbSettings s;
  s.presolve = false;  // let the search prove it, not propagation
  EXPECT_EQ(solve_bnb(b.build(), s).status, MipStatus::infeasible);
  s.presolve = true;
  EXPECT_EQ(solve_bnb(b.build(), s).status, MipStatus::infeasible);
}

TEST(BranchAndBound, InfeasibleRelaxation) {
  ProblemBuilder b(2);
  b.set_objective(Eigen::MatrixXd::Identity(2, 2).sparseView(), Eigen::Vector2d::Zero());
  Eigen::MatrixXd A(2, 2);
  A << 1, 1, -1, -1;
  b.add_rows(ConeType::nonnegative, A.sparseView(), Eigen::Vector2d(1.0, -3.0));  // x+y<=1, x+y>=3
  b.set_bounds(Eigen::Vector2d(0, 0), Eigen::Vector2d(5, 5));
  b.set_integer(0);
  EXPECT_EQ(solve_bnb(b.build()).status, MipStatus::infeasible);
}

TEST(BranchAndBound, UnboundedContinuousRay) {
  // minimize -x0 + y with x0 free above and y binary.
  ProblemBuilder b(2);
  b.set_objective(SparseMatrix(2, 2), Eigen::Vector2d(-1.0, 1.0));
  b.set_bounds(Eigen::Vector2d(0, 0), Eigen::Vector2d(kInf, 1));
  b.set_integer(1);
  EXPECT_EQ(solve_bnb(b.build()).status, MipStatus::unbounded);
}

TEST(BranchAndBound, Sos1GroupsAreDetectedAndBranchedOn) {
  // Choose one of 6 locations (Σ y = 1) for a point x, paying ‖x - target‖² and a location
  // cost; x must lie within 0.5 of the chosen location (big-M on each coordinate).
  const int L = 6;
  const int n = 2 + L;
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  P(0, 0) = P(1, 1) = 2.0;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  const Eigen::Vector2d target(0.7, -0.4);
  q.head(2) = -2.0 * target;
  for (int i = 0; i < L; ++i) q[2 + i] = 0.3 * (U(gen) + 2.0);
  ProblemBuilder b(n);
  b.set_objective(P.sparseView(), q, target.squaredNorm());
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(1, n);
  E.rightCols(L).setOnes();
  b.add_rows(ConeType::zero, E.sparseView(), Eigen::VectorXd::Ones(1));
  const double M = 10.0;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4 * L, n);
  Eigen::VectorXd rhs(4 * L);
  for (int i = 0; i < L; ++i) {
    const Eigen::Vector2d c(U(gen), U(gen));
    for (int d = 0; d < 2; ++d) {
      // ±(x_d - c_d) <= 0.5 + M (1 - y_i)
      A(4 * i + 2 * d, d) = 1.0;
      A(4 * i + 2 * d, 2 + i) = M;
      rhs[4 * i + 2 * d] = 0.5 + M + c[d];
      A(4 * i + 2 * d + 1, d) = -1.0;
      A(4 * i + 2 * d + 1, 2 + i) = M;
      rhs[4 * i + 2 * d + 1] = 0.5 + M - c[d];
    }
  }
  b.add_rows(ConeType::nonnegative, A.sparseView(), rhs);
  Eigen::VectorXd lb(n), ub(n);
  lb << -5, -5, Eigen::VectorXd::Zero(L);
  ub << 5, 5, Eigen::VectorXd::Ones(L);
  b.set_bounds(lb, ub);
  for (int i = 0; i < L; ++i) b.set_integer(2 + i);
  const Problem p = b.build();
  const BnbResult r = solve_bnb(p);
  EXPECT_EQ(r.presolve.sos1_groups_detected, 1);
  expect_matches_enumeration(p, L);
}

// Three points, each placed near one of four candidate locations (one SOS1 group of four
// binaries per point, big-M boxes), pulled towards their own targets and towards each other,
// the first two at most ρ apart (a second-order cone): 12 binaries, enumerated.
Problem three_point_layout(std::uint64_t seed) {
  const int pts = 3, L = 4, nc = 2 * pts, nb = pts * L, n = nc + nb;
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  std::uniform_real_distribution<double> C(0.0, 0.6);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  double r = 0.0;
  for (int a = 0; a < pts; ++a) {
    const Eigen::Vector2d target(U(gen), U(gen));
    for (int d = 0; d < 2; ++d) {
      P(2 * a + d, 2 * a + d) += 2.0;  // ‖x_a - target_a‖²
      q[2 * a + d] -= 2.0 * target[d];
    }
    r += target.squaredNorm();
    for (int b = a + 1; b < pts; ++b)
      for (int d = 0; d < 2; ++d) {  // 0.5 ‖x_a - x_b‖²
        P(2 * a + d, 2 * a + d) += 1.0;
        P(2 * b + d, 2 * b + d) += 1.0;
        P(2 * a + d, 2 * b + d) -= 1.0;
        P(2 * b + d, 2 * a + d) -= 1.0;
      }
    for (int i = 0; i < L; ++i) q[nc + a * L + i] = C(gen);
  }
  ProblemBuilder b(n);
  b.set_objective(P.sparseView(), q, r);
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(pts, n);
  for (int a = 0; a < pts; ++a) E.block(a, nc + a * L, 1, L).setOnes();
  b.add_rows(ConeType::zero, E.sparseView(), Eigen::VectorXd::Ones(pts));
  const double M = 10.0;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4 * nb, n);
  Eigen::VectorXd rhs(4 * nb);
  for (int a = 0; a < pts; ++a)
    for (int i = 0; i < L; ++i) {
      const Eigen::Vector2d c(U(gen), U(gen));
      const int row = 4 * (a * L + i), y = nc + a * L + i;
      for (int d = 0; d < 2; ++d) {
        // ±(x_ad - c_d) <= 0.4 + M (1 - y_ai)
        A(row + 2 * d, 2 * a + d) = 1.0;
        A(row + 2 * d, y) = M;
        rhs[row + 2 * d] = 0.4 + M + c[d];
        A(row + 2 * d + 1, 2 * a + d) = -1.0;
        A(row + 2 * d + 1, y) = M;
        rhs[row + 2 * d + 1] = 0.4 + M - c[d];
      }
    }
  b.add_rows(ConeType::nonnegative, A.sparseView(), rhs);
  // ‖x_0 - x_1‖ <= 2.5:  s = (2.5, x_0 - x_1) = b - A x.
  Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(3, n);
  for (int d = 0; d < 2; ++d) {
    Ac(1 + d, d) = -1.0;
    Ac(1 + d, 2 + d) = 1.0;
  }
  b.add_rows(ConeType::second_order, Ac.sparseView(), Eigen::Vector3d(2.5, 0.0, 0.0));
  set_box_and_binaries(b, nc, nb);
  return b.build();
}

TEST(BranchAndBound, SeveralSos1GroupsMatchEnumerationWithEitherGroupRule) {
  // The group to branch on chosen by the mass outside its largest member, or by group
  // pseudocosts with 0, 1 or 4 strong-branching samples (children solved by strong branching
  // are not solved again), with or without single binaries competing with the groups: every
  // rule reaches the enumerated optimum.
  for (std::uint64_t seed : {1, 2, 3}) {
    const Problem p = three_point_layout(seed);
    EXPECT_EQ(solve_bnb(p).presolve.sos1_groups_detected, 3);
    BnbSettings s;
    s.sos1_pseudocost = false;
    expect_matches_enumeration(p, 12, s);
    for (int rel : {0, 1, 4})
      for (bool compete : {false, true}) {
        s.sos1_pseudocost = true;
        s.sos1_reliability = rel;
        s.sos1_compete = compete;
        expect_matches_enumeration(p, 12, s);
      }
  }
}

// A small service-system design problem of the CBLIB sssd-* form (Elhedhli 2006): customers
// i with demand λ_i are assigned (a_ij, Σ_j a_ij = 1) to facilities j, each opened at one
// capacity level k (y_jk, Σ_k y_jk <= `levels_per_facility`), load Σ_i λ_i a_ij = Σ_k μ_k x_jk
// with x_jk <= y_jk, and a congestion t_j bounded below by one rotated cone per level,
// (y_jk + t_j)(t_j - x_jk) >= t_j² (t_j >= x/(1 - x) when the level is open), cost w t_j.
// Variables: t (F), x (F K), [w (3 F K)], then the binaries a (C F), y (F K) last (for
// enumerate()). With `aux` the cone is on auxiliaries w defined by equality rows, as CBLIB
// writes it; with `weak` the first cone entry is 1 + t instead of y + t (the sssd-weak form,
// no perspective).
Problem service_system(int levels_per_facility, bool aux = false, bool weak = false) {
  const int C = 3, F = 2, K = 2;
  const int nt = F, nx = F * K, nw = aux ? 3 * F * K : 0, na = C * F, ny = F * K;
  const int n = nt + nx + nw + na + ny;
  auto T = [&](int j) { return j; };
  auto X = [&](int j, int k) { return nt + j * K + k; };
  auto W = [&](int j, int k, int e) { return nt + nx + 3 * (j * K + k) + e; };
  auto Aij = [&](int i, int j) { return nt + nx + nw + i * F + j; };
  auto Y = [&](int j, int k) { return nt + nx + nw + na + j * K + k; };
  const double lambda[C] = {0.9, 1.3, 0.7};
  const double mu[K] = {1.5, 3.0};
  const double cost[C][F] = {{1.0, 2.5}, {2.0, 0.8}, {1.2, 1.1}};
  const double open[K] = {1.0, 1.6};
  const double w = 4.0;
  ProblemBuilder b(n);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < F; ++j) {
    q[T(j)] = w;
    for (int k = 0; k < K; ++k) q[Y(j, k)] = open[k];
    for (int i = 0; i < C; ++i) q[Aij(i, j)] = cost[i][j];
  }
  b.set_objective(SparseMatrix(n, n), q);
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(C + F, n);
  for (int i = 0; i < C; ++i)
    for (int j = 0; j < F; ++j) E(i, Aij(i, j)) = 1.0;
  for (int j = 0; j < F; ++j) {
    for (int i = 0; i < C; ++i) E(C + j, Aij(i, j)) = lambda[i];
    for (int k = 0; k < K; ++k) E(C + j, X(j, k)) = -mu[k];
  }
  Eigen::VectorXd e = Eigen::VectorXd::Zero(C + F);
  e.head(C).setOnes();
  b.add_rows(ConeType::zero, E.sparseView(), e);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(F + F * K, n);  // G x <= g
  Eigen::VectorXd g = Eigen::VectorXd::Zero(F + F * K);
  for (int j = 0; j < F; ++j) {
    for (int k = 0; k < K; ++k) {
      G(j, Y(j, k)) = 1.0;
      G(F + j * K + k, X(j, k)) = 1.0;
      G(F + j * K + k, Y(j, k)) = -1.0;
    }
    g[j] = levels_per_facility;
  }
  b.add_rows(ConeType::nonnegative, G.sparseView(), g);
  for (int j = 0; j < F; ++j)
    for (int k = 0; k < K; ++k) {
      // (u, v, w) = (y + t, (t - x)/2, t) (or 1 + t first): 2uv >= w², as b - A x.
      Eigen::MatrixXd R = Eigen::MatrixXd::Zero(3, n);
      if (!weak) R(0, Y(j, k)) = -1.0;
      R(0, T(j)) = -1.0;
      R(1, T(j)) = -0.5;
      R(1, X(j, k)) = 0.5;
      R(2, T(j)) = -1.0;
      Eigen::VectorXd r0 = Eigen::VectorXd::Zero(3);
      if (weak) r0[0] = 1.0;
      if (!aux) {
        b.add_rotated_soc(R.sparseView(), r0);
        continue;
      }
      // w_e = (b - A x)_e as equality rows, the cone on w.
      Eigen::MatrixXd D = R;
      for (int e = 0; e < 3; ++e) D(e, W(j, k, e)) = 1.0;
      b.add_rows(ConeType::zero, D.sparseView(), r0);
      Eigen::MatrixXd S = Eigen::MatrixXd::Zero(3, n);
      for (int e = 0; e < 3; ++e) S(e, W(j, k, e)) = -1.0;
      b.add_rotated_soc(S.sparseView(), Eigen::VectorXd::Zero(3));
    }
  Eigen::VectorXd lb = Eigen::VectorXd::Zero(n), ub = Eigen::VectorXd::Constant(n, kInf);
  for (int v = nt + nx; v < nt + nx + nw; ++v) lb[v] = -kInf;
  ub.tail(na + ny).setOnes();
  b.set_bounds(lb, ub);
  for (int v = nt + nx + nw; v < n; ++v) b.set_integer(v);
  return b.build();
}

TEST(BranchAndBound, SharedCongestionVariableIsDisaggregatedOverExclusiveLevels) {
  const Problem p = service_system(1);
  const BnbResult r = solve_bnb(p);
  EXPECT_EQ(r.presolve.epigraphs_disaggregated, 2);  // one t per facility
  expect_matches_enumeration(p, 10);
  BnbSettings plain;
  plain.disaggregate = false;
  const BnbResult rp = solve_bnb(p, plain);
  EXPECT_EQ(rp.presolve.epigraphs_disaggregated, 0);
  expect_matches_enumeration(p, 10, plain);
  // The root relaxation (the bound after one node, no heuristic) is tighter: a fractional
  // level split no longer lowers every cone's bound on t at once.
  BnbSettings one = BnbSettings{}, one_plain = plain;
  one.node_limit = one_plain.node_limit = 1;
  one.rounding_heuristic = one_plain.rounding_heuristic = false;
  const BnbResult a = solve_bnb(p, one), c = solve_bnb(p, one_plain);
  EXPECT_GT(a.best_bound, c.best_bound + 1e-3);
  EXPECT_LE(a.best_bound, r.objective + 1e-7);
}

TEST(BranchAndBound, DisaggregationThroughAuxiliariesReturnsAFeasiblePointOfTheOriginal) {
  // Cones on auxiliaries defined by equality rows (the CBF form): the reported x must satisfy
  // the original definitions w = y + t etc., not the ones through the copies
  // (expect_matches_enumeration checks the violation on the caller's problem).
  for (bool weak : {false, true}) {
    const Problem p = service_system(1, true, weak);
    const BnbResult r = solve_bnb(p);
    EXPECT_EQ(r.presolve.epigraphs_disaggregated, 2) << "weak " << weak;
    // The weak form's constant 1 becomes y (perspective) in each of the four cones.
    EXPECT_EQ(r.presolve.perspectives, weak ? 4 : 0);
    expect_matches_enumeration(p, 10);
    BnbSettings plain;
    plain.disaggregate = false;
    expect_matches_enumeration(p, 10, plain);
  }
}

TEST(BranchAndBound, SharedVariableIsKeptWhenTheLevelsAreNotExclusive) {
  // Two levels may be open at once: then max over the cones is not their sum, and splitting t
  // would cut off optima. The disaggregation must not apply.
  const Problem p = service_system(2);
  const BnbResult r = solve_bnb(p);
  EXPECT_EQ(r.presolve.epigraphs_disaggregated, 0);
  expect_matches_enumeration(p, 10);
}

TEST(BranchAndBound, DeterministicNodesAndAnswer) {
  const Problem p = random_mip(6, 10, 6, true, 4242);
  const BnbResult a = solve_bnb(p), b = solve_bnb(p);
  ASSERT_EQ(a.status, MipStatus::optimal);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.relaxations, b.relaxations);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_TRUE(a.x == b.x);
}

TEST(BranchAndBound, OptimalIncumbentDoesNotIncreaseTheSearch) {
  const Problem p = random_mip(6, 10, 6, false, 555);
  BnbSettings s;
  s.rounding_heuristic = false;
  const BnbResult cold = solve_bnb(p, s);
  ASSERT_EQ(cold.status, MipStatus::optimal);
  const BnbResult warm = solve_bnb(p, s, &cold.x);
  ASSERT_EQ(warm.status, MipStatus::optimal);
  EXPECT_LE(warm.nodes, cold.nodes);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-9 * std::max(1.0, std::abs(cold.objective)));
}

TEST(BranchAndBound, NodeLimitIsHonoured) {
  const Problem p = random_mip(6, 14, 8, false, 31);
  BnbSettings s;
  s.node_limit = 2;
  s.rounding_heuristic = false;
  const BnbResult r = solve_bnb(p, s);
  EXPECT_LE(r.nodes, 2);
  if (r.status != MipStatus::optimal) {
    EXPECT_EQ(r.status, MipStatus::node_limit);
  }
}

TEST(BranchAndBound, InvalidSettingsAreRefused) {
  const Problem p = random_mip(2, 2, 1, false, 1);
  BnbSettings s;
  s.rel_gap = -1.0;
  EXPECT_THROW(solve_bnb(p, s), std::invalid_argument);
  s = BnbSettings{};
  s.integrality_tol = 0.7;
  EXPECT_THROW(solve_bnb(p, s), std::invalid_argument);
  s = BnbSettings{};
  s.sos1_reliability = -1;
  EXPECT_THROW(solve_bnb(p, s), std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::miqp
