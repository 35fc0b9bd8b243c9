// enumerate_binaries: the families it finds, and the optimum over every assignment against the
// closed form of each fixed problem (and against our branch-and-bound).

#include "fmpc/miqp/enumerate_binaries.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kA[3] = {0.4, 1.0, 1.3};  // x >= a_l when z_l = 1
constexpr double kC[3] = {0.9, 0.2, 0.0};  // cost of z_l
constexpr double kB = 0.5;                 // x >= a_l + b w
constexpr double kD = -0.3;                // cost of w

/// Variables x, z0, z1, z2, w: minimize ½x² + Σ c_l z_l + d w subject to
///   z0 + z1 + z2 = 1 (zero cone),  x − Σ a_l z_l − b w ≥ 0,  1.5 − x ≥ 0 (nonnegative),
///   z ≥ 0, w ∈ [0, 1], all of z and w integer.
/// Fixed to (z_l = 1, w): x* = a_l + b w when that is at most 1.5 (else infeasible), with the
/// optimum ½(a_l + b w)² + c_l + d w.
Problem small_problem() {
  DenseProblem d;
  d.P = Eigen::MatrixXd::Zero(5, 5);
  d.P(0, 0) = 1.0;
  d.q = Eigen::VectorXd::Zero(5);
  for (int l = 0; l < 3; ++l) d.q[1 + l] = kC[l];
  d.q[4] = kD;
  d.A = Eigen::MatrixXd::Zero(3, 5);
  d.A.row(0) << 0, 1, 1, 1, 0;
  d.A.row(1) << -1, kA[0], kA[1], kA[2], kB;  // s = 0 − (−x + Σ a z + b w) ≥ 0
  d.A.row(2) << 1, 0, 0, 0, 0;
  d.b = Eigen::Vector3d(1.0, 0.0, 1.5);
  d.cones = {{ConeType::zero, 1}, {ConeType::nonnegative, 2}};
  d.lb = Eigen::VectorXd::Zero(5);
  d.lb[0] = -kInf;
  d.ub = Eigen::VectorXd::Constant(5, kInf);
  d.ub[4] = 1.0;
  Problem p = d.to_sparse();
  p.integer_vars = {1, 2, 3, 4};
  return p;
}

TEST(EnumerateBinaries, FindsTheOneHotRowAndTheLoneBinary) {
  const std::vector<BinaryFamily> f = binary_families(small_problem());
  ASSERT_EQ(f.size(), 2u);
  EXPECT_TRUE(f[0].one_hot);
  EXPECT_EQ(f[0].vars, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(f[0].choices(), 3);
  EXPECT_FALSE(f[1].one_hot);
  EXPECT_EQ(f[1].vars, (std::vector<int>{4}));
  EXPECT_EQ(f[1].choices(), 2);
}

TEST(EnumerateBinaries, OptimumAndEveryAssignmentMatchTheClosedForm) {
  const Problem p = small_problem();
  double best = kInf;
  for (const ConvexSolver& solver :
       {ConvexSolver([](const Problem& q) { return solve_ipm(q); }),
        ConvexSolver([](const Problem& q) { return solve_ipopt(q); })}) {
    const BinaryEnumeration e = enumerate_binaries(p, solver);
    ASSERT_EQ(e.assignments, 6);
    EXPECT_EQ(e.skipped, 0);
    EXPECT_EQ(e.failed, 0);
    best = kInf;
    long feasible = 0;
    for (long code = 0; code < e.assignments; ++code) {
      const std::vector<int> c = e.choice_of(code);
      const double x = kA[c[0]] + kB * c[1];
      if (x > 1.5) {
        EXPECT_EQ(e.statuses[static_cast<std::size_t>(code)], Status::primal_infeasible) << code;
        continue;
      }
      ++feasible;
      const double obj = 0.5 * x * x + kC[c[0]] + kD * c[1];
      best = std::min(best, obj);
      EXPECT_NEAR(e.objectives[static_cast<std::size_t>(code)], obj, 1e-7) << code;
    }
    EXPECT_EQ(e.solved, feasible);
    EXPECT_EQ(e.infeasible, e.assignments - feasible);
    EXPECT_NEAR(e.objective, best, 1e-7);
    EXPECT_LE(p.constraint_violation(e.x).absolute, 1e-7);
  }
  // The branch-and-bound agrees.
  BnbSettings s;
  s.rel_gap = 1e-10;
  s.abs_gap = 1e-12;
  const BnbResult b = solve_bnb(p, s);
  ASSERT_EQ(b.status, MipStatus::optimal);
  EXPECT_NEAR(b.objective, best, 1e-7);
}

TEST(EnumerateBinaries, KeepSkipsAssignmentsBeforeSolving) {
  int calls = 0;
  BinaryEnumerationSettings s;
  s.keep = [](const std::vector<int>& c) { return c[1] == 0; };  // w = 0 only
  const BinaryEnumeration e = enumerate_binaries(
      small_problem(),
      [&](const Problem& q) {
        ++calls;
        return solve_ipm(q);
      },
      s);
  EXPECT_EQ(e.skipped, 3);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(e.solved, 3);
  // Best with w = 0: min over l of ½a_l² + c_l.
  double best = kInf;
  for (int l = 0; l < 3; ++l) best = std::min(best, 0.5 * kA[l] * kA[l] + kC[l]);
  EXPECT_NEAR(e.objective, best, 1e-7);
}

// Variables x, v, z: minimize ½(x − 1)² + ½(v + 1)² − 2z subject to the big-M pair
// v − x <= 10(1 − z), x − v <= 10(1 − z), z ∈ [0, 1] integer. With z = 1 the pair is v = x
// written as two opposite inequalities (no strict interior): optimum x = v = 0, cost 1 − 2 = −1.
// With z = 0 the rows are slack: x = 1, v = −1, cost 0. The enumeration merges the pair into
// v = x and must keep those optima.
TEST(EnumerateBinaries, BigMPairOfASelectedBinaryKeepsItsOptimumWhenMerged) {
  DenseProblem d;
  d.P = Eigen::MatrixXd::Zero(3, 3);
  d.P(0, 0) = d.P(1, 1) = 1.0;
  d.q = Eigen::Vector3d(-1.0, 1.0, -2.0);
  d.r = 1.0;
  d.A = Eigen::MatrixXd::Zero(2, 3);
  d.A.row(0) << -1, 1, 10;  // s = 10 − (v − x + 10 z) >= 0
  d.A.row(1) << 1, -1, 10;
  d.b = Eigen::Vector2d(10.0, 10.0);
  d.cones = {{ConeType::nonnegative, 2}};
  d.lb = Eigen::Vector3d(-kInf, -kInf, 0.0);
  d.ub = Eigen::Vector3d(kInf, kInf, 1.0);
  Problem p = d.to_sparse();
  p.integer_vars = {2};
  for (const ConvexSolver& solver :
       {ConvexSolver([](const Problem& q) { return solve_ipm(q); }),
        ConvexSolver([](const Problem& q) { return solve_ipopt(q); })}) {
    const BinaryEnumeration e = enumerate_binaries(p, solver);
    ASSERT_EQ(e.assignments, 2);
    EXPECT_EQ(e.statuses[0], Status::solved);
    EXPECT_EQ(e.statuses[1], Status::solved);
    EXPECT_NEAR(e.objectives[0], 0.0, 1e-7);
    EXPECT_NEAR(e.objectives[1], -1.0, 1e-7);
    EXPECT_EQ(e.choice, (std::vector<int>{1}));
    EXPECT_NEAR(e.x[0], 0.0, 1e-6);
    EXPECT_NEAR(e.x[1], 0.0, 1e-6);
  }
}

TEST(EnumerateBinaries, RefusesWhatItCannotEnumerate) {
  auto ipm = [](const Problem& q) { return solve_ipm(q); };
  Problem none = small_problem();
  none.integer_vars.clear();
  EXPECT_THROW(enumerate_binaries(none, ipm), std::invalid_argument);
  Problem wide = small_problem();
  wide.ub[4] = 5.0;  // a lone integer that is not a binary
  EXPECT_THROW(binary_families(wide), std::invalid_argument);
  BinaryEnumerationSettings few;
  few.max_assignments = 5;
  EXPECT_THROW(enumerate_binaries(small_problem(), ipm, few), std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::miqp
