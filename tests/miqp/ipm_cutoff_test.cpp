// IpmSettings::dual_cutoff (early termination for branch-and-bound nodes): with a cutoff below
// the closed-form optimum the solve stops with Status::cutoff and a dual bound between the
// cutoff and the optimum (weak duality), in fewer iterations than the full solve; with a cutoff
// above the optimum it solves as usual; NaN is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/test_problems.hpp"

namespace fmpc::miqp {
namespace {

void check(const test_problems::ClosedForm& cf) {
  const Result full = solve_ipm(cf.problem);
  ASSERT_EQ(full.status, Status::solved);
  ASSERT_NEAR(full.info.objective, cf.objective, 1e-6 * (1.0 + std::abs(cf.objective)));
  const double scale = 1.0 + std::abs(cf.objective);
  {
    IpmSettings s;
    s.dual_cutoff = cf.objective - 0.05 * scale;
    const Result r = solve_ipm(cf.problem, s);
    ASSERT_EQ(r.status, Status::cutoff);
    EXPECT_GT(r.info.dual_objective, s.dual_cutoff);
    EXPECT_LE(r.info.dual_objective, cf.objective + 1e-7 * scale);
    EXPECT_LE(r.info.iterations, full.info.iterations);
  }
  {
    IpmSettings s;
    s.dual_cutoff = cf.objective + 0.05 * scale;
    const Result r = solve_ipm(cf.problem, s);
    ASSERT_EQ(r.status, Status::solved);
    EXPECT_NEAR(r.info.objective, cf.objective, 1e-6 * scale);
  }
  // The same through a reused workspace.
  Ipm ipm;
  ipm.setup(cf.problem);
  ipm.set_dual_cutoff(cf.objective - 0.05 * scale);
  EXPECT_EQ(ipm.solve().status, Status::cutoff);
  ipm.set_dual_cutoff(std::numeric_limits<double>::infinity());
  EXPECT_EQ(ipm.solve().status, Status::solved);
  EXPECT_THROW(ipm.set_dual_cutoff(std::nan("")), std::invalid_argument);
}

TEST(IpmCutoff, BoxProjection) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    check(test_problems::box_projection(12, false, seed));
    check(test_problems::box_projection(12, true, seed));
  }
}

TEST(IpmCutoff, BallProjection) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed)
    check(test_problems::ball_projection(8, true, seed));
}

TEST(IpmCutoff, NanInSettingsIsRefused) {
  IpmSettings s;
  s.dual_cutoff = std::nan("");
  EXPECT_THROW(solve_ipm(test_problems::box_projection(3, false, 1).problem, s),
               std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::miqp
