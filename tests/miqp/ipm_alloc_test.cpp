// The dense KKT path of the interior point performs no heap allocation in solve(): checked with
// Eigen's runtime no-malloc guard and, independently of Eigen, by counting every call of the
// global allocation functions (operator new, and malloc/calloc/realloc where the C allocator can
// be interposed, i.e. without the sanitizers, which own malloc themselves).

#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <random>

#include "fmpc/miqp/ipm.hpp"
#include "support/allocation_counter.hpp"

namespace fmpc::miqp {
namespace {

/// Dense QP with equalities, inequalities, bounds and one second-order cone.
Problem test_problem(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 12, p = 2, k = 10, c = 4;
  DenseProblem d;
  Eigen::MatrixXd L(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) L(i, j) = N(rng);
  }
  d.P = L * L.transpose() + Eigen::MatrixXd::Identity(n, n);
  d.q.resize(n);
  for (int i = 0; i < n; ++i) d.q[i] = N(rng);
  d.A.resize(p + k + c, n);
  for (int i = 0; i < p + k + c; ++i) {
    for (int j = 0; j < n; ++j) d.A(i, j) = N(rng);
  }
  d.b = Eigen::VectorXd::Zero(p + k + c);
  for (int i = p; i < p + k; ++i) d.b[i] = 1.0;
  d.b[p + k] = 10.0;  // s = b - Ax at x = 0 is strictly inside every cone
  d.cones = {{ConeType::zero, p}, {ConeType::nonnegative, k}, {ConeType::second_order, c}};
  d.lb = Eigen::VectorXd::Constant(n, -5.0);
  d.ub = Eigen::VectorXd::Constant(n, 5.0);
  return d.to_sparse();
}

TEST(IpmAlloc, DenseSolveDoesNotAllocate) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  const Problem prob = test_problem(1);
  IpmSettings s;
  s.kkt = KktBackend::dense;
  Ipm ipm;
  ipm.setup(prob, s);
  Eigen::VectorXd q2 = prob.q * 1.01;  // allocated before the guarded region

  long before = g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  const Status first = ipm.solve().status;
  ipm.update_q(q2);
  const Status second = ipm.solve().status;
  Eigen::internal::set_is_malloc_allowed(true);
  const long allocations = g_allocations.load() - before;

  EXPECT_EQ(first, Status::solved);
  EXPECT_EQ(second, Status::solved);
  EXPECT_EQ(allocations, 0);
}

TEST(IpmAlloc, SparseSolveDoesNotAllocateEither) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  // Not required by the architecture, but the sparse path keeps its symbolic analysis and all
  // numeric storage from setup(), so it allocates nothing per solve either.
  const Problem prob = test_problem(3);
  IpmSettings s;
  s.kkt = KktBackend::sparse;
  Ipm ipm;
  ipm.setup(prob, s);
  long before = g_allocations.load();
  const Status st = ipm.solve().status;
  const long allocations = g_allocations.load() - before;
  EXPECT_EQ(st, Status::solved);
  EXPECT_EQ(allocations, 0);
}

TEST(IpmAlloc, CounterSeesAllocations) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  // The counter itself works: setup() allocates (so a zero above is meaningful).
  const Problem prob = test_problem(2);
  long before = g_allocations.load();
  Ipm ipm;
  ipm.setup(prob);
  EXPECT_GT(g_allocations.load() - before, 0);
  // Eigen allocates through malloc, not operator new: the malloc hook must see it too.
  before = g_allocations.load();
  Eigen::VectorXd v(1000);
  const long vector_allocations = g_allocations.load() - before;
  v.setZero();
  EXPECT_GT(vector_allocations, 0);
}

}  // namespace
}  // namespace fmpc::miqp
