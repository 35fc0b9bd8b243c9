// BranchAndBound::setup called again on the same object with a problem of the same pattern (an
// MPC controller's solving ticks): the stages that keep their state in the B&B's workspace
// (setup's own bookkeeping and copies, reduce_problem, disaggregate_shared_epigraphs) allocate
// nothing, and every setup gives the result a fresh object gives. Heap allocations are counted
// by tests/support/allocation_counter.hpp and attributed to setup's stages through the
// stage probe of miqp/src/bnb_impl.hpp; the counts of the other stages are printed.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <random>

#include "../../miqp/src/bnb_impl.hpp"
#include "fmpc/experiments/footstep_miqcp.hpp"
#include "fmpc/miqp/branch_and_bound.hpp"
#include "fmpc/mpc/mpc_problem.hpp"
#include "support/allocation_counter.hpp"
#include "support/mpc_ticks.hpp"

namespace fmpc::miqp {
namespace {

using detail::SetupStage;

constexpr std::size_t kStages = static_cast<std::size_t>(SetupStage::done) + 1;
const char* const kStageNames[kStages] = {"own",         "reduce",      "disaggregate", "presolve",
                                          "detect_sos1", "propagation", "relaxation",   "done"};

// The probe's state: allocations per stage since the probe was installed.
std::array<long, kStages> g_stage_allocations{};
SetupStage g_stage = SetupStage::done;
long g_mark = 0;

void count_stage(SetupStage next) {
  const long now = g_allocations.load();
  g_stage_allocations[static_cast<std::size_t>(g_stage)] += now - g_mark;
  g_stage = next;
  g_mark = now;
}

// Allocations of each stage of one setup of `b` on `p`.
std::array<long, kStages> counted_setup(BranchAndBound& b, const Problem& p, const BnbSettings& s) {
  g_stage_allocations.fill(0);
  g_stage = SetupStage::done;
  g_mark = g_allocations.load();
  detail::setup_probe = &count_stage;
  b.setup(p, s);
  detail::setup_probe = nullptr;
  count_stage(SetupStage::done);
  return g_stage_allocations;
}

bool same_pattern(const SparseMatrix& a, const SparseMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
  return std::memcmp(a.outerIndexPtr(), b.outerIndexPtr(), sizeof(int) * (a.cols() + 1)) == 0 &&
         std::memcmp(a.innerIndexPtr(), b.innerIndexPtr(), sizeof(int) * a.nonZeros()) == 0;
}

bool same_pattern(const Problem& a, const Problem& b) {
  return same_pattern(a.P, b.P) && same_pattern(a.A, b.A) && a.cones == b.cones &&
         a.integer_vars == b.integer_vars && a.lb.size() == b.lb.size();
}

// Bit for bit: the status, point, objective, bound, gap and counts of two results.
void expect_identical(const BnbResult& a, const BnbResult& b) {
  EXPECT_EQ(a.status, b.status);
  ASSERT_EQ(a.x.size(), b.x.size());
  EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), sizeof(double) * a.x.size()), 0);
  EXPECT_EQ(std::memcmp(&a.objective, &b.objective, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.best_bound, &b.best_bound, sizeof(double)), 0);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.relaxations, b.relaxations);
  EXPECT_EQ(a.presolve.bounds_tightened, b.presolve.bounds_tightened);
  EXPECT_EQ(a.presolve.families_merged, b.presolve.families_merged);
  EXPECT_EQ(a.presolve.disjunctions_hulled, b.presolve.disjunctions_hulled);
  EXPECT_EQ(a.presolve.sos1_groups_detected, b.presolve.sos1_groups_detected);
  EXPECT_EQ(a.presolve.log, b.presolve.log);
}

// Two solving ticks of one window layout: the MPC problem 0.05 s apart with a different DCM
// (Table 2.2 weights, m window steps, 6 steps of 0.3 m, ESCHER-like robot).
std::array<mpc::MpcProblem, 2> two_ticks(int m) {
  return fmpc_test::two_mpc_ticks(m, 0.1, Eigen::Vector2d(0.02, -0.01),
                                  Eigen::Vector2d(0.03, 0.015));
}

BnbSettings loop_settings() {
  BnbSettings s = mpc::default_bnb_settings();
  s.presolve_log = false;
  return s;
}

void expect_own_stages_allocate_nothing(const std::array<long, kStages>& n, const char* what) {
  std::printf("%s: allocations per setup stage:", what);
  for (std::size_t k = 0; k + 1 < kStages; ++k) std::printf(" %s %ld", kStageNames[k], n[k]);
  std::printf("\n");
  EXPECT_EQ(n[static_cast<std::size_t>(SetupStage::own)], 0) << what;
  EXPECT_EQ(n[static_cast<std::size_t>(SetupStage::reduce)], 0) << what;
  EXPECT_EQ(n[static_cast<std::size_t>(SetupStage::disaggregate)], 0) << what;
}

TEST(BnbSetupAlloc, MpcTicksOfOneWindowLayoutReuseTheReductionsAndCopies) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  for (int m : {1, 2, 4}) {
    SCOPED_TRACE("m = " + std::to_string(m));
    const auto ticks = two_ticks(m);
    const Problem& p1 = ticks[0].problem;
    const Problem& p2 = ticks[1].problem;
    ASSERT_TRUE(same_pattern(p1, p2));
    ASSERT_GT((p1.b - p2.b).lpNorm<Eigen::Infinity>(), 1e-6);  // the values do differ
    const BnbSettings s = loop_settings();
    BranchAndBound b;
    b.setup(p1, s);
    b.solve();
    // The second tick, then the first again: both on a workspace set up for the pattern.
    for (const Problem* p : {&p2, &p1}) {
      const auto n = counted_setup(b, *p, s);
      expect_own_stages_allocate_nothing(n, ("m = " + std::to_string(m)).c_str());
      const BnbResult& reused = b.solve();
      ASSERT_EQ(reused.status, MipStatus::optimal);
      BranchAndBound fresh;
      fresh.setup(*p, s);
      expect_identical(reused, fresh.solve());
    }
    if (m > 1) {
      EXPECT_GT(b.result().presolve.disjunctions_hulled, 0);  // the hull was rebuilt
    }
  }
}

// The footstep MIQCPs of `fmpc gen footstep-miqcp` (separate S and C families merged, their
// disjunctions hulled): a second setup with another linear cost allocates nothing in the
// reductions either.
TEST(BnbSetupAlloc, FootstepMiqcpWithAnotherCostReusesTheReductions) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  experiments::FootstepMiqcpSpec spec;
  spec.steps = 3;
  const experiments::FootstepMiqcp inst = experiments::make_footstep_miqcp(spec, 4, "f");
  Problem p2 = inst.qp;
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> U(-0.05, 0.05);
  for (int j = 0; j < p2.q.size(); ++j)
    if (p2.q[j] != 0.0) p2.q[j] += U(gen);
  BnbSettings s;
  s.presolve_log = false;
  BranchAndBound b;
  b.setup(inst.qp, s);
  const double first = b.solve().objective;
  const auto n = counted_setup(b, p2, s);
  expect_own_stages_allocate_nothing(n, "footstep MIQCP");
  const BnbResult& reused = b.solve();
  ASSERT_EQ(reused.status, MipStatus::optimal);
  EXPECT_NE(reused.objective, first);
  EXPECT_GT(reused.presolve.families_merged, 0);
  BranchAndBound fresh;
  fresh.setup(p2, s);
  expect_identical(reused, fresh.solve());
}

// One object set up in turn on problems of different patterns and settings (MPC windows of
// 2 and 4 steps, a footstep MIQCP in conic form, presolve off) gives what a fresh object gives
// for each: nothing of an earlier setup leaks into a later one.
TEST(BnbSetupAlloc, SetupsOnOtherPatternsGiveTheFreshResult) {
  const auto m2 = two_ticks(2);
  const auto m4 = two_ticks(4);
  experiments::FootstepMiqcpSpec spec;
  spec.steps = 2;
  const experiments::FootstepMiqcp inst = experiments::make_footstep_miqcp(spec, 2, "f");
  BnbSettings no_presolve;
  no_presolve.presolve = false;
  BnbSettings with_log;
  const std::vector<std::pair<const Problem*, BnbSettings>> seq = {
      {&m2[0].problem, loop_settings()},
      {&m4[0].problem, loop_settings()},
      {&inst.conic, with_log},
      {&m2[1].problem, no_presolve},
      {&inst.qp, with_log},
      {&m4[1].problem, loop_settings()},
      {&m2[0].problem, with_log}};
  BranchAndBound shared;
  for (const auto& [p, s] : seq) {
    shared.setup(*p, s);
    const BnbResult& reused = shared.solve();
    BranchAndBound fresh;
    fresh.setup(*p, s);
    expect_identical(reused, fresh.solve());
  }
}

// BnbSettings::presolve_log off reports the same counts with no log lines.
TEST(BnbSetupAlloc, PresolveLogOffKeepsTheCounts) {
  experiments::FootstepMiqcpSpec spec;
  spec.steps = 3;
  const experiments::FootstepMiqcp inst = experiments::make_footstep_miqcp(spec, 1, "f");
  BnbSettings on, off;
  off.presolve_log = false;
  const BnbResult a = solve_bnb(inst.qp, on);
  const BnbResult b = solve_bnb(inst.qp, off);
  EXPECT_FALSE(a.presolve.log.empty());
  EXPECT_TRUE(b.presolve.log.empty());
  EXPECT_EQ(a.presolve.singleton_rows_removed, b.presolve.singleton_rows_removed);
  EXPECT_EQ(a.presolve.families_merged, b.presolve.families_merged);
  EXPECT_EQ(a.presolve.disjunctions_hulled, b.presolve.disjunctions_hulled);
  EXPECT_EQ(a.presolve.sos1_groups_detected, b.presolve.sos1_groups_detected);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.nodes, b.nodes);
}

}  // namespace
}  // namespace fmpc::miqp
