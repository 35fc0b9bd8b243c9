// fmpc gen footstep-miqcp: the generated instances (2 and 3 steps) solved by our
// branch-and-bound match the enumeration of every segment choice; determinism; the CBF file
// reads back as the conic problem; the structure (binaries, cones) is what the issue asks.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "fmpc/experiments/footstep_miqcp.hpp"
#include "fmpc/experiments/mip_bench.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/cbf_reader.hpp"
#include "fmpc/miqp/cbf_writer.hpp"
#include "fmpc/miqp/ipopt_adapter.hpp"

namespace fmpc::experiments {
namespace {

FootstepMiqcpSpec spec(int steps) {
  FootstepMiqcpSpec s;
  s.steps = steps;
  s.limits = escher_reach_limits();
  return s;
}

TEST(FootstepMiqcp, StructureHasTenBinariesPerRotatingStep) {
  for (int steps = 2; steps <= 5; ++steps) {
    const FootstepMiqcp f = make_footstep_miqcp(spec(steps), 3, "x");
    EXPECT_EQ(static_cast<int>(f.qp.integer_vars.size()), 10 * (steps - 1));
    // The residuals (x, y, yaw per step) and the epigraph variable.
    EXPECT_EQ(f.conic.num_vars(), f.qp.num_vars() + 3 * steps + 1);
    EXPECT_EQ(f.conic.P.nonZeros(), 0);
    EXPECT_EQ(f.conic.r, 0.0);  // residual form: no constant
    int socs = 0;
    for (const miqp::Cone& c : f.conic.cones) socs += c.type == miqp::ConeType::second_order;
    EXPECT_EQ(socs, 2 * steps + 1);  // two reach circles per step, one epigraph cone
  }
}

TEST(FootstepMiqcp, SameSeedSameFileDifferentSeedDifferentFile) {
  const auto a = miqp::format_cbf(make_footstep_miqcp(spec(3), 11, "a").conic);
  const auto b = miqp::format_cbf(make_footstep_miqcp(spec(3), 11, "a").conic);
  const auto c = miqp::format_cbf(make_footstep_miqcp(spec(3), 12, "a").conic);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

class FootstepBnb : public ::testing::TestWithParam<std::tuple<int, std::uint64_t>> {};

TEST_P(FootstepBnb, BranchAndBoundMatchesSegmentEnumeration) {
  const auto [steps, seed] = GetParam();
  const FootstepMiqcp f = make_footstep_miqcp(spec(steps), seed, "t");
  const miqp::Problem back = miqp::parse_cbf(miqp::format_cbf(f.conic));
  const EnumerationResult ref = enumerate_segments(f, back);
  ASSERT_TRUE(std::isfinite(ref.objective));
  EXPECT_EQ(ref.assignments, static_cast<long>(std::pow(5, steps - 1)));
  // The QP form (quadratic cost in P) has the same optimum: two formulations agree.
  const EnumerationResult ref_qp = enumerate_segments(f, f.qp);
  EXPECT_NEAR(ref_qp.objective, ref.objective, 1e-6 * std::max(1.0, std::abs(ref.objective)));
  // The pulled step is out of reach: the optimum costs something.
  EXPECT_GT(ref.objective, 1e-4);
  // With the hull reformulation of the piecewise sin/cos (one per rotating step: its S and C
  // families merged) and with the big-M rows as written.
  for (bool hull : {true, false}) {
    miqp::BnbSettings s;
    s.hull_disjunctions = hull;
    s.early_termination = hull;  // with the hull: node solves may stop at their dual bound
    const miqp::BnbResult r = miqp::solve_bnb(back, s);
    ASSERT_EQ(r.status, miqp::MipStatus::optimal) << to_string(r.status) << " hull " << hull;
    EXPECT_NEAR(r.objective, ref.objective, 1e-5 * std::max(1.0, std::abs(ref.objective)))
        << "hull " << hull;
    EXPECT_EQ(r.presolve.families_merged, steps - 1);
    EXPECT_EQ(r.presolve.disjunctions_hulled, hull ? steps - 1 : 0);
    EXPECT_LE(back.constraint_violation(r.x).scaled, 1e-6);
    for (int j : back.integer_vars) EXPECT_NEAR(r.x[j], std::round(r.x[j]), 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Instances, FootstepBnb,
                         ::testing::Combine(::testing::Values(2, 3),
                                            ::testing::Values(1u, 2u, 3u, 4u)));

// The file's residual form (objective τ alone, ½‖w‖² ≤ τ on the weighted residuals, no
// constant) lets a tight search prove the optimum to about 1e-9 relative: our branch-and-bound
// on the CBF read back, stopped at a purely relative gap of 1e-10 with its node relaxations
// solved to 1e-11, against the enumeration of every segment choice on the other formulation
// (the quadratic cost in P, each assignment a convex solve of our interior point at 1e-9,
// violations at most 3e-12). Both the objective and the proven bound agree with the enumeration
// to 1e-9 relative. With the search's default relaxation tolerance (1e-8, what `fmpc solve`
// runs) the agreement is about 1e-8: the remaining error is the relaxations' tolerance, not the
// formulation. Printed for contrast, not asserted: the same search on the expanded epigraph
// (miqp::epigraph_form of the quadratic cost, whose constant Σ w ref² is 90-1200 times the
// optimum here) lands up to 3e-7 off.
TEST(FootstepMiqcp, ResidualFormGivesTheOptimumAndItsBoundToOneInABillion) {
  miqp::BnbSettings s;
  s.rel_gap = 1e-10;
  s.abs_gap = 1e-15;
  s.gap_floor = 0.0;
  s.ipm.eps_abs = s.ipm.eps_rel = 1e-11;
  s.ipm.max_refinement_steps = 3;
  for (int steps : {2, 3}) {
    for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
      const FootstepMiqcp f = make_footstep_miqcp(spec(steps), seed, "t");
      const miqp::Problem back = miqp::parse_cbf(miqp::format_cbf(f.conic));
      EXPECT_EQ(back.P.nonZeros(), 0);
      EXPECT_EQ(back.r, 0.0);
      EXPECT_EQ((back.q.array() != 0.0).count(), 1) << "the objective is the epigraph variable";
      const EnumerationResult ref = enumerate_segments(f, f.qp);
      ASSERT_TRUE(std::isfinite(ref.objective));
      const miqp::BnbResult r = miqp::solve_bnb(back, s);
      ASSERT_EQ(r.status, miqp::MipStatus::optimal) << to_string(r.status);
      const miqp::BnbResult e = miqp::solve_bnb(miqp::epigraph_form(f.qp), s);
      const double rel_obj = (r.objective - ref.objective) / ref.objective;
      const double rel_bound = (r.best_bound - ref.objective) / ref.objective;
      std::printf(
          "steps %d seed %d: optimum %.12e; residual form: objective %+.1e, bound %+.1e relative "
          "to the enumeration (%ld nodes); expanded epigraph (constant %.2f, %.0fx the optimum): "
          "objective %+.1e\n",
          steps, static_cast<int>(seed), ref.objective, rel_obj, rel_bound, r.nodes, f.qp.r,
          f.qp.r / ref.objective, (e.objective - ref.objective) / ref.objective);
      EXPECT_LE(std::abs(rel_obj), 1e-9) << "steps " << steps << " seed " << seed;
      EXPECT_LE(std::abs(rel_bound), 1e-9) << "steps " << steps << " seed " << seed;
      EXPECT_LE(f.qp.constraint_violation(ref.x).scaled, 1e-11);
    }
  }
}

TEST(FootstepMiqcp, SuiteFilesAndReferenceCsv) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("fmpc_footstep_suite_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  FootstepGenOptions o;
  o.out_dir = dir.string();
  o.count = 3;
  o.seed = 5;
  o.spec = spec(2);
  std::ostringstream log;
  const auto names = generate_footstep_suite(o, log);
  ASSERT_EQ(names.size(), 3u);
  const auto refs = read_mip_reference_csv((dir / "reference.csv").string());
  ASSERT_EQ(refs.size(), 3u);
  for (const std::string& n : names) {
    const MipReference& r = refs.at(n);
    ASSERT_TRUE(r.objective());
    EXPECT_TRUE(r.trusted);
    const miqp::Problem p = miqp::read_cbf((dir / (n + ".cbf")).string());
    EXPECT_EQ(r.variables, p.num_vars());
    EXPECT_EQ(r.integers, static_cast<int>(p.integer_vars.size()));
    const miqp::BnbResult b = miqp::solve_bnb(p);
    EXPECT_NEAR(b.objective, *r.objective(), r.match_tolerance * std::max(1.0, *r.objective()));
  }
  std::filesystem::remove_all(dir);
}

// Ipopt over every segment choice (an independent solver) must agree with the convex-core
// enumeration that reference.csv is made of. References taken on the epigraph form with
// almost_solved points accepted undercut the optimum of footstep5_s1_001 by 2.3e-5.
TEST(FootstepMiqcp, EnumerationAgreesWithIpoptOverEverySegmentChoice) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const FootstepMiqcp f = make_footstep_miqcp(spec(3), seed, "t");
    const EnumerationResult ref = enumerate_segments(f, f.qp);
    ASSERT_TRUE(std::isfinite(ref.objective));
    double best = std::numeric_limits<double>::infinity();
    const int L = f.segments;
    for (int code = 0; code < L * L; ++code) {
      miqp::Problem q = f.qp;
      q.integer_vars.clear();
      int c = code;
      for (int first : f.first_binary) {
        const int l = c % L;
        c /= L;
        for (int k = 0; k < 2 * L; ++k) q.lb[first + k] = q.ub[first + k] = (k % L == l) ? 1 : 0;
      }
      const miqp::Result r = miqp::solve_ipopt(q);
      if (r.status == miqp::Status::solved) best = std::min(best, r.info.objective);
    }
    EXPECT_NEAR(ref.objective, best, 1e-6 * std::max(1.0, best)) << "seed " << seed;
  }
}

// footstep2_s1_005 of `fmpc gen footstep-miqcp --seed 1 --steps 2` once ended "optimal" at
// 0.06851 instead of 0.05592 (a node holding the optimum was pruned).
TEST(FootstepMiqcp, FragilePruneInstanceOfSessionOne) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("fmpc_footstep_fragile_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  FootstepGenOptions o;
  o.out_dir = dir.string();
  o.count = 6;
  o.seed = 1;
  o.spec = spec(2);
  std::ostringstream log;
  generate_footstep_suite(o, log);
  const auto refs = read_mip_reference_csv((dir / "reference.csv").string());
  const MipReference& r = refs.at("footstep2_s1_005");
  ASSERT_TRUE(r.objective());
  const miqp::Problem p = miqp::read_cbf((dir / "footstep2_s1_005.cbf").string());
  for (bool presolve : {true, false})
    for (bool hull : {true, false}) {
      miqp::BnbSettings s;
      s.presolve = presolve;
      s.hull_disjunctions = hull;
      const miqp::BnbResult b = miqp::solve_bnb(p, s);
      ASSERT_EQ(b.status, miqp::MipStatus::optimal);
      EXPECT_NEAR(b.objective, *r.objective(), 1e-6) << "presolve " << presolve << " hull " << hull;
    }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fmpc::experiments
