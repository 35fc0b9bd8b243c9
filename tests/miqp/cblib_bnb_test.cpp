// A CBLIB subset (the smallest trusted instances of ../shared/data/cblib_misocp) solved by our
// branch-and-bound, matching the reference objective of reference.csv (the CBLIB certificate
// where present, else the median over the Pajarito benchmark's solvers) within the row's
// match_tolerance. Skipped with a message when the data folder is absent. The folder is
// FMPC_SHARED_DIR/data/cblib_misocp, or the environment variable FMPC_CBLIB_DIR.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "fmpc/experiments/mip_bench.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/miqp/cbf_reader.hpp"

namespace fmpc::miqp {
namespace {

std::string cblib_dir() {
  if (const char* env = std::getenv("FMPC_CBLIB_DIR")) return env;
  return std::string(FMPC_SHARED_DIR) + "/data/cblib_misocp";
}

class CblibSubset : public ::testing::TestWithParam<const char*> {};

TEST_P(CblibSubset, BranchAndBoundMatchesReference) {
  const std::filesystem::path dir = cblib_dir();
  if (!std::filesystem::exists(dir / "reference.csv"))
    GTEST_SKIP() << "CBLIB data not found at " << dir << " (set FMPC_CBLIB_DIR)";
  const auto refs = experiments::read_mip_reference_csv((dir / "reference.csv").string());
  const std::string name = GetParam();
  ASSERT_TRUE(refs.count(name)) << name << " has no reference row";
  const experiments::MipReference& ref = refs.at(name);
  ASSERT_TRUE(ref.trusted);
  ASSERT_TRUE(ref.objective());
  const Problem p = read_cbf((dir / (name + ".cbf.gz")).string());
  BnbSettings s;
  s.time_limit_s = 30.0;
  const BnbResult r = solve_bnb(p, s);
  ASSERT_EQ(r.status, MipStatus::optimal) << to_string(r.status);
  const double want = *ref.objective();
  EXPECT_NEAR(p.objective(r.x), want, ref.match_tolerance * std::max(1.0, std::abs(want)));
  EXPECT_LE(p.constraint_violation(r.x).scaled, 1e-6);
  for (int j : p.integer_vars) EXPECT_NEAR(r.x[j], std::round(r.x[j]), 1e-6);
}

// Small trusted instances our B&B proves optimal well within the limit. tls2 (42 variables) and
// pp-n10-d10 (50) are smaller but not solved within 30 s (see docs/miqp_bnb.md, limitations).
INSTANTIATE_TEST_SUITE_P(Smallest, CblibSubset,
                         ::testing::Values("classical_20_0", "estein4_A", "estein4_B",
                                           "estein4_C"));

// clay0203h (139 variables, under a second): a leaf whose node relaxation fails in both
// attempts; the search then solves it directly with its integers substituted out (reduced
// tolerances only, pruned by a clear margin). Before that fallback it ended in numerical_error.
INSTANTIATE_TEST_SUITE_P(FailedLeaf, CblibSubset, ::testing::Values("clay0203h"));

}  // namespace
}  // namespace fmpc::miqp
