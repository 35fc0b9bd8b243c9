// fix_variables: substituting fixed variables out of a Problem, checked against the same
// problem solved by the interior point with lb = ub on the fixed variables, and by the identity
// of objective and row residuals at random points.

#include "fmpc/miqp/fix_variables.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "fmpc/miqp/ipm.hpp"

namespace fmpc::miqp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Five variables, x0 and x1 to be fixed. Rows (s = b - Ax):
///   0 zero:         x0 + x1 = 1.5            (only fixed variables: a constant row)
///   1 zero:         x0 + x2 = 0.3            (a fixed and a free variable)
///   2 nonnegative:  x1 <= 2                   (only a fixed variable: left empty)
///   3 nonnegative:  x2 + x3 + x4 <= 4
///   4-6 second order: ‖(x3 - x0, x4 - 1)‖ <= 2 + x1
/// and a strictly convex objective coupling every variable.
Problem test_problem() {
  DenseProblem d;
  const int n = 5;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd F(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) F(i, j) = normal(rng);
  d.P = F.transpose() * F + 0.5 * Eigen::MatrixXd::Identity(n, n);
  d.q.resize(n);
  for (int j = 0; j < n; ++j) d.q[j] = normal(rng);
  d.r = 0.25;
  d.A = Eigen::MatrixXd::Zero(7, n);
  d.b.resize(7);
  d.A(0, 0) = 1.0;
  d.A(0, 1) = 1.0;
  d.b[0] = 1.5;
  d.A(1, 0) = 1.0;
  d.A(1, 2) = 1.0;
  d.b[1] = 0.3;
  d.A(2, 1) = 1.0;
  d.b[2] = 2.0;
  d.A(3, 2) = d.A(3, 3) = d.A(3, 4) = 1.0;
  d.b[3] = 4.0;
  d.A(4, 1) = -1.0;  // t = 2 + x1
  d.b[4] = 2.0;
  d.A(5, 0) = 1.0;  // u1 = x3 - x0
  d.A(5, 3) = -1.0;
  d.b[5] = 0.0;
  d.A(6, 4) = -1.0;  // u2 = x4 - 1
  d.b[6] = -1.0;
  d.cones = {{ConeType::zero, 2}, {ConeType::nonnegative, 2}, {ConeType::second_order, 3}};
  d.lb.resize(n);
  d.ub.resize(n);
  d.lb << 0.0, 0.0, -1.0, -5.0, -kInf;
  d.ub << 2.0, 2.0, 1.0, 5.0, kInf;
  Problem p = d.to_sparse();
  p.var_names = {"a", "b", "c", "d", "e"};
  p.row_names = {"r0", "r1", "r2", "r3", "r4", "r5", "r6"};
  return p;
}

/// The same problem with lb = ub = value on the fixed variables.
Problem with_equal_bounds(Problem p, const std::vector<int>& vars, const Eigen::VectorXd& values) {
  for (std::size_t i = 0; i < vars.size(); ++i)
    p.lb[vars[i]] = p.ub[vars[i]] = values[static_cast<Eigen::Index>(i)];
  p.integer_vars.clear();
  p.sos1_groups.clear();
  return p;
}

TEST(FixVariables, MatchesTheFullProblemWithEqualBoundsOnASocp) {
  const Problem p = test_problem();
  const std::vector<int> vars = {0, 1};
  Eigen::VectorXd values(2);
  values << 0.5, 1.0;  // row 0 holds: 0.5 + 1.0 = 1.5
  const FixedVariables f = fix_variables(p, vars, values);
  ASSERT_EQ(f.free_vars, (std::vector<int>{2, 3, 4}));
  ASSERT_EQ(f.problem.num_vars(), 3);
  ASSERT_EQ(f.problem.num_rows(), p.num_rows());
  ASSERT_EQ(f.problem.cones, p.cones);

  IpmSettings s;
  s.eps_abs = s.eps_rel = 1e-10;
  const Result reduced = solve_ipm(f.problem, s);
  ASSERT_EQ(reduced.status, Status::solved);
  const Result full = solve_ipm(with_equal_bounds(p, vars, values), s);
  ASSERT_TRUE(has_solution(full.status)) << to_string(full.status);

  const Eigen::VectorXd x = f.full_x(reduced.x);
  EXPECT_EQ(x[0], 0.5);
  EXPECT_EQ(x[1], 1.0);
  EXPECT_LE((x - full.x).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_NEAR(p.objective(x), p.objective(full.x), 1e-7 * (1.0 + std::abs(p.objective(x))));
  // The reduced objective includes the constant from the fixed variables.
  EXPECT_NEAR(f.problem.objective(reduced.x), p.objective(x), 1e-12);
  EXPECT_LE(p.constraint_violation(x).scaled, 1e-8);
  // The mixed row x0 + x2 = 0.3 is met through its constant.
  EXPECT_NEAR(x[2], -0.2, 1e-8);
}

TEST(FixVariables, ObjectiveAndRowsAgreeWithTheFullProblemAtRandomPoints) {
  const Problem p = test_problem();
  Eigen::VectorXd values(2);
  values << 0.7, -0.4;
  const FixedVariables f = fix_variables(p, {1, 3}, values);
  ASSERT_EQ(f.free_vars, (std::vector<int>{0, 2, 4}));
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd xf(3);
    for (int k = 0; k < 3; ++k) xf[k] = normal(rng);
    const Eigen::VectorXd x = f.full_x(xf);
    EXPECT_EQ(x[1], 0.7);
    EXPECT_EQ(x[3], -0.4);
    EXPECT_NEAR(f.problem.objective(xf), p.objective(x), 1e-12 * (1.0 + std::abs(p.objective(x))));
    const Eigen::VectorXd res_full = p.b - p.A * x;
    const Eigen::VectorXd res_fixed = f.problem.b - f.problem.A * xf;
    EXPECT_LE((res_full - res_fixed).lpNorm<Eigen::Infinity>(), 1e-12);
  }
  // Bounds of the free variables, in order.
  EXPECT_EQ(f.problem.lb, f.free_part(p.lb));
  EXPECT_EQ(f.problem.ub, f.free_part(p.ub));
  EXPECT_EQ(f.problem.lb[1], -1.0);
  EXPECT_EQ(f.problem.ub[2], kInf);
}

TEST(FixVariables, RowsWithOnlyFixedVariablesStayAsEmptyConstantRows) {
  const Problem p = test_problem();
  Eigen::VectorXd values(2);
  values << 0.5, 1.0;
  const FixedVariables f = fix_variables(p, {0, 1}, values);
  const Eigen::SparseMatrix<double, Eigen::RowMajor, int> R = f.problem.A;
  // Row 0 (equality over x0, x1) and row 2 (x1 <= 2) have no free variable left.
  EXPECT_EQ(R.row(0).nonZeros(), 0);
  EXPECT_EQ(R.row(2).nonZeros(), 0);
  EXPECT_EQ(f.problem.b[0], 0.0);        // 1.5 - 0.5 - 1.0: the equality holds
  EXPECT_EQ(f.problem.b[2], 1.0);        // 2 - 1: the inequality holds with slack 1
  EXPECT_EQ(f.problem.b[1], 0.3 - 0.5);  // the mixed row carries the fixed part
  EXPECT_EQ(f.problem.b[4], 2.0 + 1.0);  // the cone's t = 2 + x1
  EXPECT_EQ(f.problem.row_names, p.row_names);
  EXPECT_EQ(f.problem.var_names, (std::vector<std::string>{"c", "d", "e"}));
}

TEST(FixVariables, AConstantEqualityRowThatFailsMakesBothFormsInfeasible) {
  const Problem p = test_problem();
  Eigen::VectorXd values(2);
  values << 0.5, 0.5;  // x0 + x1 = 1.0, not 1.5
  const FixedVariables f = fix_variables(p, {0, 1}, values);
  EXPECT_EQ(f.problem.b[0], 0.5);
  const Result reduced = solve_ipm(f.problem);
  EXPECT_EQ(reduced.status, Status::primal_infeasible);
  const Result full = solve_ipm(with_equal_bounds(p, {0, 1}, values));
  EXPECT_EQ(full.status, Status::primal_infeasible);
}

TEST(FixVariables, FixingEveryVariableLeavesTheObjectiveValueAsConstant) {
  const Problem p = test_problem();
  Eigen::VectorXd values(5);
  values << 0.5, 1.0, -0.2, 0.3, 1.1;
  const FixedVariables f = fix_variables(p, {0, 1, 2, 3, 4}, values);
  EXPECT_TRUE(f.free_vars.empty());
  EXPECT_EQ(f.problem.num_vars(), 0);
  EXPECT_EQ(f.problem.num_rows(), p.num_rows());
  const Eigen::VectorXd x = f.full_x(Eigen::VectorXd(0));
  EXPECT_EQ(x, values);
  EXPECT_NEAR(f.problem.r, p.objective(x), 1e-12);
  EXPECT_LE((f.problem.b - (p.b - p.A * x)).lpNorm<Eigen::Infinity>(), 1e-15);
}

TEST(FixVariables, KeepsIntegerMarksAndSos1MembersOfTheFreeVariables) {
  Problem p = test_problem();
  p.integer_vars = {1, 2, 3};
  p.sos1_groups = {{1, 2, 3}, {0, 2}};
  Eigen::VectorXd values(1);
  values << 1.0;
  const FixedVariables f = fix_variables(p, {1}, values);
  ASSERT_EQ(f.free_vars, (std::vector<int>{0, 2, 3, 4}));
  EXPECT_EQ(f.problem.integer_vars, (std::vector<int>{1, 2}));
  // {1, 2, 3} keeps {2, 3} (free indices 1, 2); {0, 2} keeps both.
  ASSERT_EQ(f.problem.sos1_groups.size(), 2u);
  EXPECT_EQ(f.problem.sos1_groups[0], (std::vector<int>{1, 2}));
  EXPECT_EQ(f.problem.sos1_groups[1], (std::vector<int>{0, 1}));
  EXPECT_NO_THROW(f.problem.validate());
}

TEST(FixVariables, RefusesMismatchedRepeatedOrOutOfRangeInput) {
  const Problem p = test_problem();
  Eigen::VectorXd one(1);
  one << 1.0;
  EXPECT_THROW(fix_variables(p, {0, 1}, one), std::invalid_argument);
  EXPECT_THROW(fix_variables(p, {5}, one), std::invalid_argument);
  EXPECT_THROW(fix_variables(p, {-1}, one), std::invalid_argument);
  Eigen::VectorXd two(2);
  two << 1.0, 2.0;
  EXPECT_THROW(fix_variables(p, {2, 2}, two), std::invalid_argument);
  Eigen::VectorXd nan(1);
  nan << std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fix_variables(p, {0}, nan), std::invalid_argument);
  const FixedVariables f = fix_variables(p, {0}, one);
  EXPECT_THROW(f.full_x(Eigen::VectorXd(2)), std::invalid_argument);
  EXPECT_THROW(f.free_part(Eigen::VectorXd(2)), std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::miqp
