// The interior point set up again on a problem of the same shapes and nonzero pattern (other
// values) reuses its workspace: that setup() and the solve() after it perform no heap
// allocation, checked with Eigen's runtime no-malloc guard and by counting every call of the
// global allocation functions (operator new, and malloc/calloc/realloc where the C allocator
// can be interposed, i.e. without the sanitizers); and they give bit for bit what a fresh
// workspace gives.

#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <string>
#include <vector>

#include "fmpc/miqp/ipm.hpp"
#include "support/allocation_counter.hpp"

namespace fmpc::miqp {
namespace {

/// A sparse QP with equalities, inequalities, one second-order cone and finite bounds on some
/// variables; `seed` draws the values, `pattern_seed` the nonzero pattern, so two problems with
/// the same `pattern_seed` have the same shapes and pattern and different values.
Problem sparse_problem(unsigned pattern_seed, unsigned seed) {
  std::mt19937 pat(pattern_seed);
  std::mt19937 rng(seed);
  std::bernoulli_distribution keep(0.3);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.5, 2.0);
  const int n = 20, p = 3, k = 14, c = 4;
  const int m = p + k + c;
  std::vector<Triplet> trip;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      if (j == i % n || keep(pat)) trip.emplace_back(i, j, N(rng));
    }
  }
  Problem prob;
  prob.A.resize(m, n);
  prob.A.setFromTriplets(trip.begin(), trip.end());
  trip.clear();
  for (int j = 0; j < n; ++j) {
    trip.emplace_back(j, j, U(rng) + 1.0);
    if (j + 1 < n) {
      const double v = 0.3 * N(rng);
      trip.emplace_back(j, j + 1, v);
      trip.emplace_back(j + 1, j, v);
    }
  }
  prob.P.resize(n, n);
  prob.P.setFromTriplets(trip.begin(), trip.end());
  prob.q.resize(n);
  for (int j = 0; j < n; ++j) prob.q[j] = N(rng);
  prob.b = Eigen::VectorXd::Zero(m);
  for (int i = p; i < p + k; ++i) prob.b[i] = U(rng);
  prob.b[p + k] = 10.0 * U(rng);  // s = b - Ax at x = 0 strictly inside every cone
  prob.cones = {{ConeType::zero, p}, {ConeType::nonnegative, k}, {ConeType::second_order, c}};
  const double inf = std::numeric_limits<double>::infinity();
  prob.lb = Eigen::VectorXd::Constant(n, -inf);
  prob.ub = Eigen::VectorXd::Constant(n, inf);
  for (int j = 0; j < n; j += 2) prob.lb[j] = -3.0 * U(rng);
  for (int j = 0; j < n; j += 3) prob.ub[j] = 3.0 * U(rng);
  return prob;
}

/// Bitwise equality of two solutions (the reused workspace must compute what a fresh one does).
void expect_same_result(const Result& a, const Result& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.info.iterations, b.info.iterations);
  EXPECT_EQ(a.info.objective, b.info.objective);
  EXPECT_TRUE(a.x == b.x);
  EXPECT_TRUE(a.y == b.y);
  EXPECT_TRUE(a.z == b.z);
  EXPECT_TRUE(a.s == b.s);
}

class IpmSetupReuse : public ::testing::TestWithParam<KktBackend> {};

// setup() on a workspace that solved a problem of the same shapes and nonzero pattern (other
// values of P, q, A, b and the bounds, as the B&B relaxation of each MPC tick) and the solve
// after it allocate nothing, and give bit for bit what a fresh workspace gives.
TEST_P(IpmSetupReuse, SamePatternSetupAndSolveDoNotAllocate) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  IpmSettings s;
  s.kkt = GetParam();
  const Problem first = sparse_problem(7, 1);
  const Problem second = sparse_problem(7, 2);  // built before the counted region
  ASSERT_TRUE(first.A.nonZeros() == second.A.nonZeros());
  ASSERT_FALSE(first.q.isApprox(second.q));
  Ipm ipm;
  ipm.setup(first, s);
  ASSERT_EQ(ipm.solve().status, Status::solved);

  const long before = g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  ipm.setup(second, s);
  const Result& again = ipm.solve();
  Eigen::internal::set_is_malloc_allowed(true);
  const long allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(again.status, Status::solved);

  Ipm fresh;
  fresh.setup(second, s);
  expect_same_result(again, fresh.solve());
}

// The same for a third problem after the second: the state a solve leaves behind (iterates,
// regularization, a retry's backup) does not leak into the next setup's results.
TEST_P(IpmSetupReuse, ThirdSetupStillMatchesAFreshWorkspace) {
  IpmSettings s;
  s.kkt = GetParam();
  Ipm ipm;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Problem prob = sparse_problem(11, seed);
    ipm.setup(prob, s);
    const Result& reused = ipm.solve();
    Ipm fresh;
    fresh.setup(prob, s);
    expect_same_result(reused, fresh.solve());
  }
}

// A different pattern after the first one is rebuilt correctly (and may allocate): the
// reused workspace then matches a fresh one as well.
TEST_P(IpmSetupReuse, DifferentPatternMatchesAFreshWorkspace) {
  IpmSettings s;
  s.kkt = GetParam();
  Ipm ipm;
  ipm.setup(sparse_problem(5, 1), s);
  ASSERT_EQ(ipm.solve().status, Status::solved);
  const Problem other = sparse_problem(6, 2);
  ipm.setup(other, s);
  const Result& reused = ipm.solve();
  Ipm fresh;
  fresh.setup(other, s);
  expect_same_result(reused, fresh.solve());
}

INSTANTIATE_TEST_SUITE_P(Backends, IpmSetupReuse,
                         ::testing::Values(KktBackend::dense, KktBackend::sparse,
                                           KktBackend::automatic),
                         [](const ::testing::TestParamInfo<KktBackend>& info) {
                           return std::string(to_string(info.param));
                         });

}  // namespace
}  // namespace fmpc::miqp
