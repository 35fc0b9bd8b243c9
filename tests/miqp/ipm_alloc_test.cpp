// The dense KKT path of the interior point performs no heap allocation in solve(): checked with
// Eigen's runtime no-malloc guard and, independently of Eigen, by counting every call of the
// global allocation functions (operator new, and malloc/calloc/realloc where the C allocator can
// be interposed, i.e. without the sanitizers, which own malloc themselves).

#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "fmpc/miqp/ipm.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

// The replacements pair operator new with malloc and operator delete with free, which GCC's
// -Wmismatched-new-delete cannot see through once they are inlined.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpragmas"
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  count();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  count();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__) && defined(__GLIBC__)
#define FMPC_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  count();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
#endif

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
  const Problem prob = test_problem(1);
  IpmSettings s;
  s.kkt = KktBackend::dense;
  Ipm ipm;
  ipm.setup(prob, s);
  Eigen::VectorXd q2 = prob.q * 1.01;  // allocated before the guarded region

  g_allocations = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  const Status first = ipm.solve().status;
  ipm.update_q(q2);
  const Status second = ipm.solve().status;
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;

  EXPECT_EQ(first, Status::solved);
  EXPECT_EQ(second, Status::solved);
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(IpmAlloc, SparseSolveDoesNotAllocateEither) {
  // Not required by the architecture, but the sparse path keeps its symbolic analysis and all
  // numeric storage from setup(), so it allocates nothing per solve either.
  const Problem prob = test_problem(3);
  IpmSettings s;
  s.kkt = KktBackend::sparse;
  Ipm ipm;
  ipm.setup(prob, s);
  g_allocations = 0;
  g_counting = true;
  const Status st = ipm.solve().status;
  g_counting = false;
  EXPECT_EQ(st, Status::solved);
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(IpmAlloc, CounterSeesAllocations) {
  // The counter itself works: setup() allocates (so a zero above is meaningful).
  const Problem prob = test_problem(2);
  g_allocations = 0;
  g_counting = true;
  Ipm ipm;
  ipm.setup(prob);
  g_counting = false;
  EXPECT_GT(g_allocations.load(), 0);
#ifdef FMPC_COUNT_MALLOC
  // Eigen allocates through malloc, not operator new: the malloc hook must see it too.
  g_allocations = 0;
  g_counting = true;
  Eigen::VectorXd v(1000);
  g_counting = false;
  v.setZero();
  EXPECT_GT(g_allocations.load(), 0);
#endif
}

}  // namespace
}  // namespace fmpc::miqp
