// One shared problem set (test_problems.hpp) solved by every convex solver: our interior
// point, Ipopt through the adapter, and (QPs only) our active set. Each pair must agree on the
// objective to 1e-6 relative and, where the minimizer is unique (P ≻ 0), on x to 1e-5; the
// planted optimum is a fourth, independent reference.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fmpc/miqp/active_set.hpp"
#include "fmpc/miqp/ipm.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"
#include "fmpc/miqp/test_problems.hpp"

namespace fmpc::miqp {
namespace {

namespace tp = test_problems;

double rel_diff(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

/// Objectives to 1e-6 relative, x to 1e-5 when unique.
void expect_agree(const Result& a, const Result& b, bool x_unique, const std::string& what) {
  ASSERT_EQ(a.status, Status::solved) << what << ": " << to_string(a.status);
  ASSERT_EQ(b.status, Status::solved) << what << ": " << to_string(b.status);
  EXPECT_LT(rel_diff(a.info.objective, b.info.objective), 1e-6)
      << what << ": " << a.info.objective << " vs " << b.info.objective;
  if (x_unique) {
    EXPECT_LT((a.x - b.x).lpNorm<Eigen::Infinity>(), 1e-5) << what;
  }
}

/// The 20 QPs of the shared set: sizes, constraint mixes and bounds vary with the seed.
tp::QpSpec qp_spec(std::uint64_t seed) {
  tp::QpSpec spec;
  spec.n = 5 + static_cast<int>(seed % 4) * 3;        // 5, 8, 11, 14
  spec.m_eq = static_cast<int>(seed % 3);             // 0, 1, 2
  spec.m_in = 4 + static_cast<int>((seed * 7) % 12);  // 4 .. 15
  spec.bounds = seed % 2 == 0;
  spec.density = 0.3 + 0.1 * static_cast<double>(seed % 5);
  return spec;
}

/// The 10 SOCPs of the shared set.
tp::SocpSpec socp_spec(std::uint64_t seed) {
  tp::SocpSpec spec;
  spec.n = 8 + static_cast<int>(seed % 3) * 3;  // 8, 11, 14
  spec.m_eq = static_cast<int>(seed % 2) + 1;
  spec.m_in = static_cast<int>(seed % 4) + 1;
  spec.soc_dims = seed % 2 == 0 ? std::vector<int>{3, 4} : std::vector<int>{2, 3, 5};
  return spec;
}

TEST(CrossSolver, StrictlyConvexQpsAgreeAcrossIpmActiveSetAndIpopt) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    tp::PlantedSolution sol;
    const Problem p = tp::random_strictly_convex_qp(qp_spec(seed), seed, &sol);
    const std::string tag = "qp seed " + std::to_string(seed);
    const Result ipm = solve_ipm(p);
    const Result ipopt = solve_ipopt(p);
    const Result as = solve_active_set(p);
    expect_agree(ipm, ipopt, true, tag + " ipm/ipopt");
    expect_agree(as, ipopt, true, tag + " active-set/ipopt");
    expect_agree(as, ipm, true, tag + " active-set/ipm");
    EXPECT_LT(rel_diff(ipm.info.objective, sol.objective), 1e-6) << tag << " ipm/planted";
    EXPECT_LT((as.x - sol.x).lpNorm<Eigen::Infinity>(), 1e-5) << tag << " active-set/planted";
  }
}

// On these SOCPs the optimum lies on cone boundaries where the objective grows only through the
// cones' curvature, so an interior point's x error scales like the square root of its duality
// gap: at the default 1e-8 tolerances x is within ~6e-5 of the planted optimum while the
// objective is within 1e-8. So the objectives are compared at the default tolerances and x at
// 1e-10, where the gap is small enough for x to agree to 1e-5.
TEST(CrossSolver, SocpsAgreeAcrossIpmAndIpopt) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    tp::PlantedSolution sol;
    const Problem p = tp::random_socp(socp_spec(seed), seed, &sol);
    const std::string tag = "socp seed " + std::to_string(seed);
    const Result ipm = solve_ipm(p);
    const Result ipopt = solve_ipopt(p);
    expect_agree(ipm, ipopt, false, tag + " ipm/ipopt");
    EXPECT_LT(rel_diff(ipm.info.objective, sol.objective), 1e-7) << tag << " ipm/planted";
    EXPECT_LT(rel_diff(ipopt.info.objective, sol.objective), 1e-6) << tag << " ipopt/planted";
    EXPECT_LT((ipopt.x - sol.x).lpNorm<Eigen::Infinity>(), 1e-5) << tag << " ipopt/planted";
    IpmSettings tight;
    tight.eps_abs = tight.eps_rel = 1e-10;
    const Result ipm_tight = solve_ipm(p, tight);
    // 1e-10 is near what double precision allows here: almost_solved is an acceptable stop.
    ASSERT_TRUE(has_solution(ipm_tight.status)) << tag << ": " << to_string(ipm_tight.status);
    EXPECT_LT((ipm_tight.x - sol.x).lpNorm<Eigen::Infinity>(), 1e-5)
        << tag << " ipm(1e-10)/planted";
    EXPECT_LT((ipm_tight.x - ipopt.x).lpNorm<Eigen::Infinity>(), 1e-5)
        << tag << " ipm(1e-10)/ipopt";
  }
}

TEST(CrossSolver, RankDeficientQpsAndLpsAgreeOnTheOptimalValue) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const tp::QpSpec spec = qp_spec(seed);
    const Problem qp = tp::random_rank_deficient_qp(spec, spec.n / 2, seed);
    expect_agree(solve_ipm(qp), solve_ipopt(qp), false,
                 "rank-deficient qp " + std::to_string(seed));
    const Problem lp = tp::random_lp(spec, seed);
    expect_agree(solve_ipm(lp), solve_ipopt(lp), false, "lp " + std::to_string(seed));
  }
}

TEST(CrossSolver, PrimalInfeasibleQpsAreDetectedByEverySolver) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Problem p = tp::primal_infeasible_qp(8, 6, seed);
    EXPECT_EQ(solve_ipm(p).status, Status::primal_infeasible) << seed;
    EXPECT_EQ(solve_ipopt(p).status, Status::primal_infeasible) << seed;
    EXPECT_EQ(solve_active_set(p).status, Status::primal_infeasible) << seed;
  }
}

TEST(CrossSolver, UnboundedProblemsAreDualInfeasibleForIpmAndIpopt) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    for (bool linear : {true, false}) {
      const Problem p = tp::dual_infeasible_qp(6, 8, linear, seed);
      EXPECT_EQ(solve_ipm(p).status, Status::dual_infeasible) << seed << " linear " << linear;
      EXPECT_EQ(solve_ipopt(p).status, Status::dual_infeasible) << seed << " linear " << linear;
    }
  }
}

TEST(CrossSolver, ClosedFormsAreMetByEverySolver) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    for (bool as_rows : {false, true}) {
      const tp::ClosedForm box = tp::box_projection(7, as_rows, seed);
      for (const Result& r :
           {solve_ipm(box.problem), solve_ipopt(box.problem), solve_active_set(box.problem)}) {
        ASSERT_EQ(r.status, Status::solved) << seed;
        EXPECT_LT((r.x - box.x).lpNorm<Eigen::Infinity>(), 1e-6) << seed << " rows " << as_rows;
      }
    }
    const tp::ClosedForm ball = tp::ball_projection(5, true, seed);
    for (const Result& r : {solve_ipm(ball.problem), solve_ipopt(ball.problem)}) {
      ASSERT_EQ(r.status, Status::solved) << seed;
      EXPECT_LT((r.x - ball.x).lpNorm<Eigen::Infinity>(), 1e-6) << seed << " ball";
    }
  }
}

}  // namespace
}  // namespace fmpc::miqp
