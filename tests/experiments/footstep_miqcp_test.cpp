// fmpc gen footstep-miqcp: the generated instances (2 and 3 steps) solved by our
// branch-and-bound match the enumeration of every segment choice; determinism; the CBF file
// reads back as the conic problem; the structure (binaries, cones) is what the issue asks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fmpc/experiments/footstep_miqcp.hpp"
#include "fmpc/experiments/mip_bench.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/cbf_reader.hpp"
#include "fmpc/miqp/cbf_writer.hpp"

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
    EXPECT_EQ(f.conic.num_vars(), f.qp.num_vars() + 1);  // the epigraph variable
    EXPECT_EQ(f.conic.P.nonZeros(), 0);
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
  const miqp::BnbResult r = miqp::solve_bnb(back);
  ASSERT_EQ(r.status, miqp::MipStatus::optimal) << to_string(r.status);
  EXPECT_NEAR(r.objective, ref.objective, 1e-5 * std::max(1.0, std::abs(ref.objective)));
  EXPECT_LE(back.constraint_violation(r.x).scaled, 1e-6);
  for (int j : back.integer_vars) EXPECT_NEAR(r.x[j], std::round(r.x[j]), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Instances, FootstepBnb,
                         ::testing::Combine(::testing::Values(2, 3),
                                            ::testing::Values(1u, 2u, 3u, 4u)));

TEST(FootstepMiqcp, SuiteFilesAndReferenceCsv) {
  const auto dir = std::filesystem::temp_directory_path() / "fmpc_footstep_suite_test";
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

}  // namespace
}  // namespace fmpc::experiments
