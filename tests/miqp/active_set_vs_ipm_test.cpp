// The active-set solver and the interior point agree on the shared seeded problem set of
// test_problems.hpp (strictly convex QPs with equalities, inequalities and bounds), and both
// reach the planted optimum.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>

#include "fmpc/miqp/active_set.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/test_problems.hpp"

namespace fmpc::miqp {
namespace {

// True when the normals of the rows (and bounds) active at the planted optimum are linearly
// independent (LICQ), which makes the multipliers unique.
bool unique_multipliers(const Problem& p, const test_problems::PlantedSolution& planted) {
  const Eigen::MatrixXd A(p.A);
  const int n = p.num_vars();
  Eigen::MatrixXd active(0, n);
  auto append = [&](const Eigen::RowVectorXd& row) {
    active.conservativeResize(active.rows() + 1, n);
    active.row(active.rows() - 1) = row;
  };
  for (int i = 0; i < p.num_rows(); ++i) {
    if (std::abs(planted.s[i]) <= 1e-12) append(A.row(i));
  }
  if (p.lb.size() == n) {
    for (int i = 0; i < n; ++i) {
      if (std::abs(planted.x[i] - p.lb[i]) <= 1e-12 || std::abs(planted.x[i] - p.ub[i]) <= 1e-12) {
        append(Eigen::RowVectorXd::Unit(n, i));
      }
    }
  }
  if (active.rows() == 0) return true;
  if (active.rows() > n) return false;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(active);
  const Eigen::VectorXd sv = svd.singularValues();
  return sv[sv.size() - 1] > 1e-6 * sv[0];
}

TEST(ActiveSetVsIpm, AgreeOnSharedRandomStrictlyConvexQps) {
  int compared = 0, unique = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    test_problems::QpSpec spec;
    spec.n = 2 + static_cast<int>(seed % 5) * 7;  // 2 .. 30
    spec.m_eq = static_cast<int>(seed % 3);
    if (spec.m_eq >= spec.n) spec.m_eq = spec.n - 1;
    spec.m_in = 2 * spec.n;
    spec.bounds = seed % 2 == 0;
    test_problems::PlantedSolution planted;
    const Problem p = test_problems::random_strictly_convex_qp(spec, seed, &planted);

    const Result as = solve_active_set(p);
    IpmSettings settings;
    settings.kkt = KktBackend::dense;
    settings.eps_abs = settings.eps_rel = 1e-10;  // x is compared, not only the objective
    const Result ip = solve_ipm(p, settings);
    ASSERT_EQ(as.status, Status::solved) << "seed " << seed;
    ASSERT_EQ(ip.status, Status::solved) << "seed " << seed;

    const double scale = 1.0 + planted.x.cwiseAbs().maxCoeff();
    EXPECT_LE((as.x - planted.x).cwiseAbs().maxCoeff(), 1e-9 * scale) << "seed " << seed;
    EXPECT_LE((as.x - ip.x).cwiseAbs().maxCoeff(), 1e-6 * scale) << "seed " << seed;
    const double obj_scale = 1.0 + std::abs(planted.objective);
    EXPECT_NEAR(as.info.objective, planted.objective, 1e-9 * obj_scale) << "seed " << seed;
    EXPECT_NEAR(as.info.objective, ip.info.objective, 1e-7 * obj_scale) << "seed " << seed;
    // Where the planted active rows (and bounds) are linearly independent the multipliers
    // are unique and must agree too; otherwise only stationarity is compared (dual residual).
    if (unique_multipliers(p, planted)) {
      const double z_scale = 1.0 + planted.z.cwiseAbs().maxCoeff();
      EXPECT_LE((as.z - planted.z).cwiseAbs().maxCoeff(), 1e-8 * z_scale) << "seed " << seed;
      EXPECT_LE((as.z - ip.z).cwiseAbs().maxCoeff(), 1e-4 * z_scale) << "seed " << seed;
      if (spec.bounds) {
        EXPECT_LE((as.y - planted.y).cwiseAbs().maxCoeff(), 1e-8 * z_scale) << "seed " << seed;
      }
      ++unique;
    }
    EXPECT_LE(as.info.dual_residual, 1e-9 * obj_scale);
    ++compared;
  }
  EXPECT_EQ(compared, 40);
  EXPECT_GT(unique, 20);
}

TEST(ActiveSetVsIpm, BothReportTheSharedInfeasibleQp) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Problem p = test_problems::primal_infeasible_qp(8, 16, seed);
    EXPECT_EQ(solve_active_set(p).status, Status::primal_infeasible) << "seed " << seed;
    EXPECT_EQ(solve_ipm(p).status, Status::primal_infeasible) << "seed " << seed;
  }
}

}  // namespace
}  // namespace fmpc::miqp
