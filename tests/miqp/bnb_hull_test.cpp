// The branch-and-bound's hull reformulation of big-M piecewise-linear disjunctions
// (miqp/src/bnb_reduce.hpp): applied when the big-M rows are valid, refused when they cut into
// another member's piece, and in both cases the optimum equals the enumeration of the members
// (a closed form per member, and the interior point on each fixed-binary problem).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/ipm.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// v = f(θ), piecewise linear through (0, 0), (1, 1), (2, 0.5), (3, 2).
const double kPhi[4] = {0.0, 1.0, 2.0, 3.0};
const double kF[4] = {0.0, 1.0, 0.5, 2.0};
double slope(int l) { return (kF[l + 1] - kF[l]) / (kPhi[l + 1] - kPhi[l]); }
double intercept(int l) { return kF[l] - slope(l) * kPhi[l]; }

// What both test problems share: the objective (θ − a)² with θ = x_0 (linear terms added by
// the caller), rows collected one at a time with their right-hand sides, θ ∈ [−1, 4], and the
// binaries x_first .. x_{n−1}.
struct DisjunctiveProblem {
  DenseProblem d;
  int n = 0;
  std::vector<Eigen::VectorXd> rows;
  std::vector<double> rhs;

  DisjunctiveProblem(int vars, double a) : n(vars) {
    d.P = Eigen::MatrixXd::Zero(n, n);
    d.P(0, 0) = 2.0;
    d.q = Eigen::VectorXd::Zero(n);
    d.q[0] = -2.0 * a;
    d.r = a * a;
  }
  // The row Σ coefficient·x_j with right-hand side b (A x + s = b, so a ≤ row when s ≥ 0).
  void row(std::initializer_list<std::pair<int, double>> e, double b) {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(n);
    for (auto [j, v] : e) r[j] = v;
    rows.push_back(r);
    rhs.push_back(b);
  }
  // The rows stacked, the first `zero_rows` of them equalities, the rest inequalities.
  Problem finish(int zero_rows, int first_binary) {
    d.A.resize(static_cast<int>(rows.size()), n);
    d.b.resize(static_cast<int>(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i) {
      d.A.row(static_cast<int>(i)) = rows[i].transpose();
      d.b[static_cast<int>(i)] = rhs[i];
    }
    d.cones = {{ConeType::zero, zero_rows},
               {ConeType::nonnegative, static_cast<int>(rows.size()) - zero_rows}};
    d.lb = Eigen::VectorXd::Constant(n, -kInf);
    d.ub = Eigen::VectorXd::Constant(n, kInf);
    d.lb[0] = -1.0;
    d.ub[0] = 4.0;
    for (int z = first_binary; z < n; ++z) {
      d.lb[z] = 0.0;
      d.ub[z] = 1.0;
      d.integer_vars.push_back(z);
    }
    return d.to_sparse();
  }
};

// x = (θ, v, z0, z1, z2); minimize (θ − a)² + c v with the members selected by big-M rows
// (M per row: `m_theta` for the interval rows, `m_v` for the piece rows).
Problem disjunction(double a, double c, double m_theta, double m_v) {
  DisjunctiveProblem p(5, a);
  p.d.q[1] = c;
  p.row({{2, 1.0}, {3, 1.0}, {4, 1.0}}, 1.0);  // Σ z = 1 (zero cone)
  for (int l = 0; l < 3; ++l) {
    const int z = 2 + l;
    p.row({{0, -1.0}, {z, m_theta}}, m_theta - kPhi[l]);     // φ_l − θ ≤ M(1 − z)
    p.row({{0, 1.0}, {z, m_theta}}, m_theta + kPhi[l + 1]);  // θ − φ_{l+1} ≤ M(1 − z)
    p.row({{1, 1.0}, {0, -slope(l)}, {z, m_v}}, m_v + intercept(l));  // v ≤ gθ + h + M(1 − z)
    p.row({{1, -1.0}, {0, slope(l)}, {z, m_v}}, m_v - intercept(l));  // v ≥ gθ + h − M(1 − z)
  }
  return p.finish(1, 2);
}

// The union of the pieces: min over members of the closed-form minimum on the piece.
double closed_form(double a, double c) {
  double best = kInf;
  for (int l = 0; l < 3; ++l) {
    const double t = std::clamp(a - 0.5 * c * slope(l), kPhi[l], kPhi[l + 1]);
    best = std::min(best, (t - a) * (t - a) + c * (slope(l) * t + intercept(l)));
  }
  return best;
}

// The problem as written, whatever its rows mean: the interior point on each fixed choice.
double enumerate_fixed(const Problem& p) {
  double best = kInf;
  for (int l = 0; l < 3; ++l) {
    Problem f = p;
    for (int z = 2; z < 5; ++z) f.lb[z] = f.ub[z] = z == 2 + l ? 1.0 : 0.0;
    const Result r = solve_ipm(f);
    if (r.status == Status::solved) best = std::min(best, r.info.objective);
  }
  return best;
}

TEST(BnbHull, ValidBigMIsReplacedByTheHullAndKeepsTheOptimum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ua(-0.5, 3.5), uc(-3.0, 3.0);
  for (int k = 0; k < 25; ++k) {
    const double a = ua(rng), c = uc(rng);
    const Problem p = disjunction(a, c, 5.0, 5.0);
    const double ref = closed_form(a, c);
    EXPECT_NEAR(enumerate_fixed(p), ref, 1e-6);
    for (bool hull : {true, false}) {
      BnbSettings s;
      s.hull_disjunctions = hull;
      const BnbResult r = solve_bnb(p, s);
      ASSERT_EQ(r.status, MipStatus::optimal) << "a " << a << " c " << c << " hull " << hull;
      EXPECT_NEAR(r.objective, ref, 1e-6) << "a " << a << " c " << c << " hull " << hull;
      EXPECT_EQ(r.presolve.disjunctions_hulled, hull ? 1 : 0);
      EXPECT_LE(p.constraint_violation(r.x).scaled, 1e-6);
      // The returned x is the caller's (no hull copies), and v is the piece's value.
      ASSERT_EQ(r.x.size(), 5);
      int member = -1;
      for (int l = 0; l < 3; ++l)
        if (r.x[2 + l] > 0.5) member = l;
      ASSERT_GE(member, 0);
      EXPECT_NEAR(r.x[1], slope(member) * r.x[0] + intercept(member), 1e-6);
    }
  }
}

TEST(BnbHull, BigMThatCutsAnotherPieceIsLeftAlone) {
  // M = 0.6 on the interval rows: z_0 = 0 still forces θ ≥ 0 − 0.6 and θ ≤ 1.6, which cuts
  // member 2's piece [2, 3]. The rows then do not describe the union of the pieces, and the
  // hull of the union would be a relaxation of them: the reduction must refuse.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ua(-0.5, 3.5), uc(-3.0, 3.0);
  for (int k = 0; k < 15; ++k) {
    const double a = ua(rng), c = uc(rng);
    const Problem p = disjunction(a, c, 0.6, 5.0);
    const double ref = enumerate_fixed(p);
    const BnbResult r = solve_bnb(p);
    EXPECT_EQ(r.presolve.disjunctions_hulled, 0);
    // Refused because of the check, not because the family went unrecognized.
    const bool refused = std::any_of(r.presolve.log.begin(), r.presolve.log.end(), [](auto& s) {
      return s.find("cut into another member's piece") != std::string::npos;
    });
    EXPECT_TRUE(refused);
    if (!std::isfinite(ref)) {
      EXPECT_EQ(r.status, MipStatus::infeasible);
      continue;
    }
    ASSERT_EQ(r.status, MipStatus::optimal) << "a " << a << " c " << c;
    EXPECT_NEAR(r.objective, ref, 1e-6) << "a " << a << " c " << c;
  }
}

// Two families on the same three intervals of θ, as the separate S and C binaries of a piecewise
// sin/cos: z pieces v = f(θ), concave through (0, 0), (1, 1), (2, 1), (3, 0), written as a
// cosine about its nominal yaw is (the upper rows hold for every θ, so they carry no binary, and
// the flat middle one, v ≤ 1, is a bound of v alone); y pieces w = k(θ) through (0, 0), (1, 1),
// (2, 0.5), (3, 2) with big-M rows. x = (θ, v, w, z0..z2, y0..y2); minimize
// (θ − a)² + c v + d w.
const double kFlat[4] = {0.0, 1.0, 1.0, 0.0};
double flat_slope(int l) { return kFlat[l + 1] - kFlat[l]; }
double flat_intercept(int l) { return kFlat[l] - flat_slope(l) * kPhi[l]; }

Problem linked_families(double a, double c, double d) {
  DisjunctiveProblem p(9, a);
  p.d.q[1] = c;
  p.d.q[2] = d;
  const double M = 5.0;
  p.row({{3, 1.0}, {4, 1.0}, {5, 1.0}}, 1.0);  // Σ z = 1
  p.row({{6, 1.0}, {7, 1.0}, {8, 1.0}}, 1.0);  // Σ y = 1
  for (int l = 0; l < 3; ++l) {
    for (int z : {3 + l, 6 + l}) {
      p.row({{0, -1.0}, {z, M}}, M - kPhi[l]);
      p.row({{0, 1.0}, {z, M}}, M + kPhi[l + 1]);
    }
    const int z = 3 + l, y = 6 + l;
    if (flat_slope(l) == 0.0) {
      p.row({{1, 1.0}}, flat_intercept(l));  // v ≤ 1 for every θ: a singleton row
    } else {
      p.row({{1, 1.0}, {0, -flat_slope(l)}}, flat_intercept(l));  // v ≤ chord, every θ
    }
    p.row({{1, -1.0}, {0, flat_slope(l)}, {z, M}}, M - flat_intercept(l));
    p.row({{2, 1.0}, {0, -slope(l)}, {y, M}}, M + intercept(l));
    p.row({{2, -1.0}, {0, slope(l)}, {y, M}}, M - intercept(l));
  }
  return p.finish(2, 3);
}

TEST(BnbHull, FlatPieceBoundedByAVariableBoundIsRecognizedAndLinkedFamiliesMerge) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ua(-0.5, 3.5), uc(-3.0, 3.0);
  for (int k = 0; k < 25; ++k) {
    const double a = ua(rng), c = uc(rng), d = uc(rng);
    const Problem p = linked_families(a, c, d);
    // Closed form: on member l, (θ − a)² + (c g_l + d k_l) θ + const over its interval.
    double ref = kInf;
    for (int l = 0; l < 3; ++l) {
      const double g = c * flat_slope(l) + d * slope(l);
      const double t = std::clamp(a - 0.5 * g, kPhi[l], kPhi[l + 1]);
      ref = std::min(ref, (t - a) * (t - a) + c * (flat_slope(l) * t + flat_intercept(l)) +
                              d * (slope(l) * t + intercept(l)));
    }
    const BnbResult r = solve_bnb(p);
    ASSERT_EQ(r.status, MipStatus::optimal) << "a " << a << " c " << c << " d " << d;
    EXPECT_NEAR(r.objective, ref, 1e-6) << "a " << a << " c " << c << " d " << d;
    EXPECT_EQ(r.presolve.families_merged, 1);
    EXPECT_EQ(r.presolve.disjunctions_hulled, 1);
    EXPECT_LE(p.constraint_violation(r.x).scaled, 1e-6);
    BnbSettings plain;
    plain.hull_disjunctions = false;
    const BnbResult r0 = solve_bnb(p, plain);
    ASSERT_EQ(r0.status, MipStatus::optimal);
    EXPECT_NEAR(r0.objective, ref, 1e-6);
  }
}

}  // namespace
}  // namespace fmpc::miqp
