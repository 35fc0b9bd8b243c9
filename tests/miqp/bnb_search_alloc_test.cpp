// BranchAndBound::solve() on a kept object, after a first solve of a problem of the same
// pattern (an MPC controller's solving ticks), allocates nothing: the candidate's continuous
// part re-optimized with its integers substituted out (fix_variables into a kept workspace),
// the node pool, the relaxations strong branching keeps for the children, the SOS1 group
// candidates and the result. Every result is bit for bit what a fresh object gives. Heap
// allocations are counted by tests/support/allocation_counter.hpp.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/fix_variables.hpp"
#include "fmpc/mpc/mpc_problem.hpp"
#include "support/allocation_counter.hpp"
#include "support/mpc_ticks.hpp"

namespace fmpc::miqp {
namespace {

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// Pattern and values, bit for bit.
bool same_bits(const SparseMatrix& a, const SparseMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros() ||
      !a.isCompressed() || !b.isCompressed())
    return false;
  const std::size_t nnz = static_cast<std::size_t>(a.nonZeros());
  return std::memcmp(a.outerIndexPtr(), b.outerIndexPtr(), sizeof(int) * (a.cols() + 1)) == 0 &&
         std::memcmp(a.innerIndexPtr(), b.innerIndexPtr(), sizeof(int) * nnz) == 0 &&
         std::memcmp(a.valuePtr(), b.valuePtr(), sizeof(double) * nnz) == 0;
}

void expect_identical(const FixedVariables& a, const FixedVariables& b) {
  EXPECT_EQ(a.free_vars, b.free_vars);
  EXPECT_TRUE(same_bits(a.fixed_x, b.fixed_x));
  const Problem& p = a.problem;
  const Problem& q = b.problem;
  EXPECT_TRUE(same_bits(p.P, q.P));
  EXPECT_TRUE(same_bits(p.A, q.A));
  EXPECT_TRUE(same_bits(p.q, q.q));
  EXPECT_TRUE(same_bits(p.r, q.r));
  EXPECT_TRUE(same_bits(p.b, q.b));
  EXPECT_TRUE(same_bits(p.lb, q.lb));
  EXPECT_TRUE(same_bits(p.ub, q.ub));
  EXPECT_EQ(p.cones, q.cones);
  EXPECT_EQ(p.integer_vars, q.integer_vars);
  EXPECT_EQ(p.sos1_groups, q.sos1_groups);
  EXPECT_EQ(p.var_names, q.var_names);
  EXPECT_EQ(p.row_names, q.row_names);
  EXPECT_EQ(p.name, q.name);
}

// Bit for bit: the status, point, objective, bound, gap and counts of two results.
void expect_identical(const BnbResult& a, const BnbResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.objective, b.objective));
  EXPECT_TRUE(same_bits(a.best_bound, b.best_bound));
  EXPECT_TRUE(same_bits(a.gap, b.gap));
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.relaxations, b.relaxations);
  EXPECT_EQ(a.incumbent_updates, b.incumbent_updates);
  EXPECT_EQ(a.propagation_prunes, b.propagation_prunes);
  EXPECT_EQ(a.early_terminations, b.early_terminations);
  EXPECT_EQ(a.leaves_solved_directly, b.leaves_solved_directly);
}

// Random MIQP / MISOCP with the pattern fixed by the sizes: nc continuous variables in [-5, 5]
// (strictly convex), nb >= 2 group binaries, m dense random rows with a planted feasible point,
// two SOS1 rows Σ y = 1 over the first `group` binaries and the next `group` (the first also
// given as an SOS1 group), and with `cone` the row ‖x_{0..2} - c‖ ≤ ρ + gᵀy.
// Names on variables and rows; one explicit zero in P and one in A (kept by the pattern).
// Other seeds give the same pattern with other values.
Problem random_mip(int nc, int nb, int m, int group, bool cone, std::uint64_t seed) {
  if (nc < 3 || group < 2 || 2 * group > nb) throw std::invalid_argument("random_mip: sizes");
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int n = nc + nb;
  Eigen::MatrixXd M(nc, nc);
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j < nc; ++j) M(i, j) = N(gen);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  P.topLeftCorner(nc, nc) = M.transpose() * M / nc + 0.1 * Eigen::MatrixXd::Identity(nc, nc);
  for (int i = 0; i < nb; ++i) P(nc + i, nc + i) = 0.1 + 0.5 * U(gen);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = 2.0 * N(gen);
  Eigen::VectorXd x0(n);
  for (int i = 0; i < nc; ++i) x0[i] = 2.0 * (U(gen) - 0.5);
  for (int i = 0; i < nb; ++i)
    x0[nc + i] = i == 0 || i == group || (i >= 2 * group && U(gen) < 0.5) ? 1.0 : 0.0;
  ProblemBuilder b(n);
  SparseMatrix Ps = P.sparseView();
  b.set_objective(Ps, q);
  Eigen::MatrixXd A(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = N(gen);
  Eigen::VectorXd rhs = A * x0;
  for (int i = 0; i < m; ++i) rhs[i] += U(gen);
  b.add_rows(ConeType::nonnegative, A.sparseView(), rhs);
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(2, n);
  E.block(0, nc, 1, group).setOnes();
  E.block(1, nc + group, 1, group).setOnes();
  b.add_rows(ConeType::zero, E.sparseView(), Eigen::VectorXd::Ones(2));
  if (cone) {
    Eigen::Vector3d c(N(gen), N(gen), N(gen));
    Eigen::VectorXd g(nb);
    for (int i = 0; i < nb; ++i) g[i] = U(gen);
    const double rho = (x0.head(3) - c).norm() * (0.6 + 0.3 * U(gen));
    Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(4, n);
    Ac.block(0, nc, 1, nb) = -g.transpose();
    Ac.block(1, 0, 3, 3) = -Eigen::Matrix3d::Identity();
    Eigen::Vector4d bc(rho + g.dot(x0.tail(nb)) + 0.5, -c.x(), -c.y(), -c.z());
    b.add_rows(ConeType::second_order, Ac.sparseView(), bc);
  }
  Eigen::VectorXd lb(n), ub(n);
  lb << Eigen::VectorXd::Constant(nc, -5.0), Eigen::VectorXd::Zero(nb);
  ub << Eigen::VectorXd::Constant(nc, 5.0), Eigen::VectorXd::Ones(nb);
  b.set_bounds(lb, ub);
  for (int i = 0; i < nb; ++i) b.set_integer(nc + i);
  Problem p = b.build();
  // Explicit zeros (entries of the pattern whose value is 0): the first binary's diagonal entry
  // of P (its only one) and the first entry of A.
  p.P.valuePtr()[p.P.outerIndexPtr()[nc]] = 0.0;
  p.A.valuePtr()[p.A.outerIndexPtr()[0]] = 0.0;
  for (int j = 0; j < n; ++j)
    p.var_names.push_back("variable_with_a_long_name_" + std::to_string(j));
  for (int i = 0; i < p.num_rows(); ++i)
    p.row_names.push_back("row_with_a_long_name_" + std::to_string(i));
  p.name = "random_mip_with_a_long_name";
  std::vector<int> grp;
  for (int i = 0; i < group; ++i) grp.push_back(nc + i);
  p.sos1_groups.push_back(grp);
  return p;
}

// A point with the binaries at an assignment (one member of each group, among others) and the
// continuous part far outside the rows: a candidate whose continuous part has to be
// re-optimized.
Eigen::VectorXd violating_candidate(const Problem& p, int nc, int nb, int group, int member) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.num_vars());
  for (int i = 0; i < nc; ++i) x[i] = i % 2 == 0 ? 4.5 : -4.5;
  for (int i = 0; i < nb; ++i)
    x[nc + i] = i == member || i == (member + 1) % group + group || i % 3 == 2 ? 1.0 : 0.0;
  return x;
}

TEST(FixVariablesWorkspace, SamePatternRewritesValuesWithoutAllocating) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  const int nc = 6, nb = 9, m = 5, group = 4;
  const Problem p1 = random_mip(nc, nb, m, group, true, 1);
  const Problem p2 = random_mip(nc, nb, m, group, true, 2);
  ASSERT_TRUE(p1.P.isCompressed() && p1.A.isCompressed());
  ASSERT_EQ(p1.A.nonZeros(), p2.A.nonZeros());
  // Fix the last binaries (the group keeps two free members: 0 and 1).
  std::vector<int> vars;
  for (int i = 2; i < nb; ++i) vars.push_back(nc + i);
  Eigen::VectorXd v1(vars.size()), v2(vars.size());
  for (std::size_t k = 0; k < vars.size(); ++k) {
    v1[k] = k % 2 == 0 ? 1.0 : 0.0;
    v2[k] = k % 3 == 0 ? 0.0 : 1.0;
  }
  FixedVariablesWorkspace ws;
  fix_variables(p1, vars, v1, ws);
  EXPECT_FALSE(ws.reused);
  expect_identical(ws.fixed, fix_variables(p1, vars, v1));
  EXPECT_EQ(ws.fixed.problem.sos1_groups.size(), 1u);
  EXPECT_EQ(ws.fixed.problem.integer_vars.size(), 2u);

  for (const auto& [p, v] : {std::pair{&p2, v2}, std::pair{&p1, v2}, std::pair{&p2, v1}}) {
    ASSERT_TRUE(ws.reusable(*p, vars));
    const long before = g_allocations.load();
    fix_variables(*p, vars, v, ws);
    EXPECT_EQ(g_allocations.load() - before, 0);
    EXPECT_TRUE(ws.reused);
    expect_identical(ws.fixed, fix_variables(*p, vars, v));
  }

  // Another fixed set, then a problem of another pattern: built afresh, still the same result.
  std::vector<int> others(vars.begin() + 1, vars.end());
  const Eigen::VectorXd w = v1.tail(others.size());
  EXPECT_FALSE(ws.reusable(p2, others));
  fix_variables(p2, others, w, ws);
  EXPECT_FALSE(ws.reused);
  expect_identical(ws.fixed, fix_variables(p2, others, w));
  const Problem p3 = random_mip(nc, nb, m + 1, group, true, 3);
  EXPECT_FALSE(ws.reusable(p3, others));
  fix_variables(p3, others, w, ws);
  EXPECT_FALSE(ws.reused);
  expect_identical(ws.fixed, fix_variables(p3, others, w));
  // Every variable fixed: an empty problem over no variables.
  std::vector<int> all(static_cast<std::size_t>(p3.num_vars()));
  for (int j = 0; j < p3.num_vars(); ++j) all[static_cast<std::size_t>(j)] = j;
  const Eigen::VectorXd x = violating_candidate(p3, nc, nb, group, 1);
  fix_variables(p3, all, x, ws);
  expect_identical(ws.fixed, fix_variables(p3, all, x));
  fix_variables(p3, all, 0.5 * x, ws);
  EXPECT_TRUE(ws.reused);
  expect_identical(ws.fixed, fix_variables(p3, all, 0.5 * x));
}

TEST(FixVariablesWorkspace, InvalidInputIsRefusedAndTheNextCallStillMatches) {
  const Problem p = random_mip(4, 5, 3, 2, false, 4);
  const std::vector<int> vars = {4, 5, 6};
  const Eigen::Vector3d v(1.0, 0.0, 0.0);
  FixedVariablesWorkspace ws;
  fix_variables(p, vars, v, ws);
  EXPECT_THROW(fix_variables(p, {4, 4}, Eigen::Vector2d(1.0, 0.0), ws), std::invalid_argument);
  EXPECT_THROW(fix_variables(p, vars, Eigen::Vector2d(1.0, 0.0), ws), std::invalid_argument);
  EXPECT_THROW(fix_variables(p, vars, Eigen::Vector3d(1.0, NAN, 0.0), ws), std::invalid_argument);
  EXPECT_THROW(fix_variables(p, {4, 5, 99}, v, ws), std::invalid_argument);
  fix_variables(p, vars, Eigen::Vector3d(0.0, 1.0, 0.0), ws);
  EXPECT_TRUE(ws.reused);
  expect_identical(ws.fixed, fix_variables(p, vars, Eigen::Vector3d(0.0, 1.0, 0.0)));
}

// solve() of `b` set up on `p` with candidate `c`: the allocations it made, and its result
// against a fresh object's.
long counted_solve(BranchAndBound& b, const Problem& p, const Eigen::VectorXd& c,
                   const BnbSettings& s, const char* what) {
  b.setup(p, s);
  b.add_candidate(c);
  const long before = g_allocations.load();
  const BnbResult& reused = b.solve();
  const long n = g_allocations.load() - before;
  BranchAndBound fresh;
  fresh.setup(p, s);
  fresh.add_candidate(c);
  const BnbResult& ref = fresh.solve();
  EXPECT_EQ(ref.status, MipStatus::optimal) << what;
  expect_identical(reused, ref);
  std::printf("%s: %ld nodes, %ld relaxations, %ld allocations in solve()\n", what, reused.nodes,
              reused.relaxations, n);
  return n;
}

// Branching trees (single binaries by reliability pseudocosts with strong branching, an SOS1
// group split by group pseudocosts with its strong-branching children kept) whose root leaves
// the gap open, so the candidate (binaries at an assignment, continuous part outside the rows)
// is re-optimized. Once the object has solved both problems of the pattern (its node pool then
// holds as many nodes as either tree has at once), solving either again allocates nothing.
TEST(BnbSearchAlloc, BranchingTreesWithAReoptimizedCandidateAllocateNothingTheSecondTime) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  const int nc = 6, nb = 10, m = 6, group = 4;
  for (bool cone : {false, true}) {
    for (std::uint64_t seed : {12, 14}) {
      SCOPED_TRACE("cone " + std::to_string(cone) + ", seed " + std::to_string(seed));
      const Problem p1 = random_mip(nc, nb, m, group, cone, seed);
      const Problem p2 = random_mip(nc, nb, m, group, cone, seed + 100);
      const Eigen::VectorXd c1 = violating_candidate(p1, nc, nb, group, 1);
      const Eigen::VectorXd c2 = violating_candidate(p2, nc, nb, group, 2);
      ASSERT_GT(p1.constraint_violation(c1).scaled, 1e-3);
      ASSERT_GT(p2.constraint_violation(c2).scaled, 1e-3);
      const BnbSettings s;
      // The roots leave the gap open (the candidates are evaluated) and the trees branch.
      for (const Problem* p : {&p1, &p2}) {
        BranchAndBound plain;
        plain.setup(*p, s);
        ASSERT_GT(plain.solve().nodes, 2);
      }
      BranchAndBound b;
      counted_solve(b, p1, c1, s, "first pattern, first solve");
      counted_solve(b, p2, c2, s, "second problem of the pattern, first solve");
      EXPECT_EQ(counted_solve(b, p1, c1, s, "first problem again"), 0);
      EXPECT_EQ(counted_solve(b, p2, c2, s, "second problem again"), 0);
    }
  }
}

// Two solving ticks of one MPC window layout (docs/mpc.md) late in the walk with the DCM well
// ahead of the plan (as after a push): the second tick's candidate is the first tick's
// solution, which violates the new dynamics rows, and both trees branch (7, 13 and 19 nodes
// for m = 2, 3, 4).
std::array<mpc::MpcProblem, 2> two_ticks(int m) {
  return fmpc_test::two_mpc_ticks(m, 3.95, Eigen::Vector2d(0.32, -0.01),
                                  Eigen::Vector2d(0.12, 0.045));
}

TEST(BnbSearchAlloc, MpcTickWithThePreviousSolutionAsCandidateAllocatesNothing) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  const BnbSettings s = mpc::default_bnb_settings();
  for (int m : {2, 3, 4}) {
    SCOPED_TRACE("m = " + std::to_string(m));
    const auto ticks = two_ticks(m);
    const Problem& p2 = ticks[1].problem;
    BranchAndBound b;
    b.setup(ticks[0].problem, s);
    b.add_candidate(ticks[0].nominal_point());
    const Eigen::VectorXd previous = b.solve().x;
    ASSERT_EQ(previous.size(), p2.num_vars());
    ASSERT_GT(p2.constraint_violation(previous).scaled, 1e-3);
    // Without the candidate the same tree needs one relaxation less: the candidate's
    // continuous part is re-optimized.
    BranchAndBound plain;
    plain.setup(p2, s);
    const BnbResult& without = plain.solve();
    ASSERT_GT(without.nodes, 2);
    const long n = counted_solve(b, p2, previous, s, ("m = " + std::to_string(m)).c_str());
    EXPECT_EQ(b.result().relaxations, without.relaxations + 1);
    EXPECT_EQ(n, 0);
  }
}

}  // namespace
}  // namespace fmpc::miqp
