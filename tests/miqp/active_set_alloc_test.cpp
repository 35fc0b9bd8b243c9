// No heap allocation inside ActiveSetQp::solve() after setup (cold, warm and hot starts).
//
// Eigen allocates through std::malloc (not operator new), so this file counts both: the global
// operator new/delete are replaced, and malloc/calloc/realloc/free are interposed on glibc's
// __libc_* entry points. A sanity test checks that the counter sees an Eigen allocation.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "fmpc/miqp/active_set.hpp"

#include "support/allocation_counter.hpp"

namespace fmpc::miqp {
namespace {

struct Qp {
  Eigen::MatrixXd H, A_eq, A_in;
  Eigen::VectorXd g, b_eq, b_in;
};

Qp random_qp(std::mt19937& rng, int n, int m_eq, int m_in) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto gauss = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) M(i, j) = N(rng);
    return M;
  };
  Qp p;
  const Eigen::MatrixXd M = gauss(n, n);
  p.H = M.transpose() * M / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  p.g = 3.0 * gauss(n, 1);
  p.A_eq = gauss(m_eq, n);
  p.A_in = gauss(m_in, n);
  const Eigen::VectorXd x0 = gauss(n, 1);
  p.b_eq = p.A_eq * x0;
  p.b_in = p.A_in * x0;
  for (int i = 0; i < m_in; ++i) p.b_in[i] += U(rng);
  return p;
}

#define SKIP_WITHOUT_COUNTER() \
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan"

TEST(ActiveSetAlloc, CounterSeesEigenAndNewAllocations) {
  SKIP_WITHOUT_COUNTER();
  const long before = g_allocations.load();
  Eigen::VectorXd v(1000);
  v.setZero();
  const long after_eigen = g_allocations.load();
  auto p = std::make_unique<int>(3);
  const long after_new = g_allocations.load();
  EXPECT_GT(after_eigen, before);
  EXPECT_GT(after_new, after_eigen);
  EXPECT_EQ(v.sum() + *p, 3.0);
}

TEST(ActiveSetAlloc, SolveDoesNotAllocate) {
  SKIP_WITHOUT_COUNTER();
  std::mt19937 rng(42);
  std::normal_distribution<double> N(0.0, 1.0);
  for (const int n : {2, 6, 20, 60, 100}) {
    Qp p = random_qp(rng, n, n / 5, 2 * n);
    ActiveSetQp qp;
    qp.setup(p.H, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in);
    Eigen::VectorXd g2 = p.g;
    std::vector<int> warm = {0, 1, 2};

    long before = g_allocations.load();
    const ActiveSetResult& cold = qp.solve();
    EXPECT_EQ(g_allocations.load() - before, 0) << "cold, n=" << n;
    ASSERT_EQ(cold.status, Status::solved);
    EXPECT_GT(cold.iterations, 0);

    for (int i = 0; i < n; ++i) g2[i] *= 1.0 + 0.01 * N(rng);
    before = g_allocations.load();
    qp.update_g(g2);
    const ActiveSetResult& hot = qp.solve_hot();
    EXPECT_EQ(g_allocations.load() - before, 0) << "hot, n=" << n;
    ASSERT_EQ(hot.status, Status::solved);

    before = g_allocations.load();
    const ActiveSetResult& w = qp.solve(std::span<const int>(warm));
    EXPECT_EQ(g_allocations.load() - before, 0) << "warm, n=" << n;
    ASSERT_EQ(w.status, Status::solved);
  }
}

TEST(ActiveSetAlloc, InfeasibleSolveDoesNotAllocate) {
  SKIP_WITHOUT_COUNTER();
  std::mt19937 rng(43);
  Qp p = random_qp(rng, 10, 2, 20);
  p.A_in.row(19) = -p.A_in.row(0);
  p.b_in[19] = -p.b_in[0] - 1.0;
  ActiveSetQp qp;
  qp.setup(p.H, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in);
  const long before = g_allocations.load();
  const ActiveSetResult& r = qp.solve();
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(r.status, Status::primal_infeasible);
}

}  // namespace
}  // namespace fmpc::miqp
