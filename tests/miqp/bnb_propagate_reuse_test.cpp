// The branch-and-bound's bound propagation (miqp/src/bnb_propagate.hpp) set up again on a
// problem of the same shapes and nonzero pattern reuses its storage: that setup(), and the
// propagate() and probe_sos1() calls after it, perform no heap allocation (counted through the
// global allocation functions: operator new, and malloc/calloc/realloc where the C allocator
// can be interposed, i.e. without the sanitizers); and they derive the bounds a fresh
// propagator derives.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <vector>

#include "../../miqp/src/bnb_propagate.hpp"
#include "fmpc/experiments/footstep_miqcp.hpp"
#include "support/allocation_counter.hpp"

namespace fmpc::miqp {
namespace {

/// A footstep MIQCP and the same problem with other values and the same pattern: every
/// linear row scaled by its own positive factor (the same feasible set, other entries of A and
/// b) and the inequality rows loosened a little; its S and C families as SOS1 groups.
struct Instance {
  Problem first, second;
  std::vector<char> is_int;
  std::vector<std::vector<int>> groups;
};

Instance footstep_instance(std::uint64_t seed) {
  experiments::FootstepMiqcpSpec spec;
  spec.steps = 3;
  const experiments::FootstepMiqcp fs = experiments::make_footstep_miqcp(spec, seed, "a");
  Instance in;
  in.first = fs.conic;
  in.second = fs.conic;
  Problem& p = in.second;
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<double> U(0.5, 2.0);
  Eigen::VectorXd factor = Eigen::VectorXd::Ones(p.num_rows());
  int row = 0;
  for (const Cone& c : p.cones) {
    for (int i = row; i < row + c.dim; ++i) {
      if (c.type == ConeType::second_order) continue;
      factor[i] = U(rng);
      if (c.type == ConeType::nonnegative) p.b[i] += 1e-3 * (1.0 + std::abs(p.b[i]));
      p.b[i] *= factor[i];
    }
    row += c.dim;
  }
  for (int j = 0; j < p.A.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(p.A, j); it; ++it) it.valueRef() *= factor[it.row()];
  in.is_int.assign(in.first.num_vars(), 0);
  for (int j : in.first.integer_vars) in.is_int[j] = 1;
  for (int first : fs.first_binary) {
    for (int family = 0; family < 2; ++family) {
      std::vector<int> g;
      for (int k = 0; k < fs.segments; ++k) g.push_back(first + family * fs.segments + k);
      in.groups.push_back(g);
    }
  }
  return in;
}

bool same_pattern(const SparseMatrix& a, const SparseMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
  for (Eigen::Index j = 0; j <= a.outerSize(); ++j)
    if (a.outerIndexPtr()[j] != b.outerIndexPtr()[j]) return false;
  for (Eigen::Index p = 0; p < a.nonZeros(); ++p)
    if (a.innerIndexPtr()[p] != b.innerIndexPtr()[p]) return false;
  return true;
}

/// The problem's bounds with every binary in [0, 1] (the footstep problems give them so).
void bounds_of(const Problem& p, std::vector<double>& l, std::vector<double>& u) {
  l.assign(p.lb.data(), p.lb.data() + p.num_vars());
  u.assign(p.ub.data(), p.ub.data() + p.num_vars());
}

TEST(PropagatorReuse, SamePatternSetupPropagateAndProbeDoNotAllocate) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  const Instance in = footstep_instance(3);
  ASSERT_TRUE(same_pattern(in.first.A, in.second.A));
  ASSERT_FALSE(in.first.b == in.second.b);
  detail::Propagator prop;
  std::vector<double> l, u;
  bounds_of(in.first, l, u);
  prop.setup(in.first, in.is_int);
  ASSERT_TRUE(prop.propagate(l, u, 4));
  ASSERT_TRUE(prop.probe_sos1(l, u, in.groups, 4));
  std::vector<double> l2, u2;
  bounds_of(in.second, l2, u2);  // sized before the counted region

  const long before = g_allocations.load();
  prop.setup(in.second, in.is_int);
  const bool ok1 = prop.propagate(l2, u2, 4);
  const bool ok2 = prop.probe_sos1(l2, u2, in.groups, 4);
  const bool ok3 = prop.propagate(l2, u2, 4);
  const long allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0);
  ASSERT_TRUE(ok1 && ok2 && ok3);

  // A fresh propagator on the second problem derives the same bounds, bit for bit.
  detail::Propagator fresh;
  std::vector<double> l3, u3;
  bounds_of(in.second, l3, u3);
  fresh.setup(in.second, in.is_int);
  ASSERT_TRUE(fresh.propagate(l3, u3, 4));
  ASSERT_TRUE(fresh.probe_sos1(l3, u3, in.groups, 4));
  ASSERT_TRUE(fresh.propagate(l3, u3, 4));
  EXPECT_TRUE(l2 == l3);
  EXPECT_TRUE(u2 == u3);
  // And propagation did something: some bound moved from the problem's own.
  std::vector<double> l0, u0;
  bounds_of(in.second, l0, u0);
  EXPECT_TRUE(l2 != l0 || u2 != u0);
}

TEST(PropagatorReuse, CounterSeesTheFirstSetup) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  const Instance in = footstep_instance(4);
  const long before = g_allocations.load();
  detail::Propagator prop;
  prop.setup(in.first, in.is_int);
  EXPECT_GT(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace fmpc::miqp
