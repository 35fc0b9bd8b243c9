// Heap allocations of the receding-horizon MPC's control ticks (counter of
// tests/support/allocation_counter.hpp), on the closed loop of `fmpc bench mpc` (6 steps of
// 0.3 m, Table 2.2 with m = 1, 2, 4, a 270 N forward push of 0.1 s midway through the third
// step) with a point-mass LIPM plant written here, at 250 Hz.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "fmpc/dynamics/com_height.hpp"
#include "fmpc/mpc/angular_momentum.hpp"
#include "fmpc/mpc/receding_horizon.hpp"
#include "fmpc/mpc/support_hull.hpp"
#include "support/allocation_counter.hpp"

namespace fmpc::mpc {
namespace {

constexpr int kStages = 7;  // SolveStage::input .. SolveStage::record

// Allocations per stage of the solving ticks, read by the controller's stage probe.
struct StageCounts {
  std::array<long, kStages> total{};
  std::array<long, kStages> max_in_one{};
  long mark = 0;
  static void probe(SolveStage s, void* self) {
    auto* c = static_cast<StageCounts*>(self);
    const long now = g_allocations.load();
    const std::size_t i = static_cast<std::size_t>(s);
    c->total[i] += now - c->mark;
    c->max_in_one[i] = std::max(c->max_in_one[i], now - c->mark);
    c->mark = now;
  }
  long at(SolveStage s) const { return total[static_cast<std::size_t>(s)]; }
};

struct TickCounts {
  long ticks = 0, allocations = 0, max_in_one_tick = 0;
  void add(long n) {
    ++ticks;
    allocations += n;
    max_in_one_tick = std::max(max_in_one_tick, n);
  }
};

struct LoopCounts {
  TickCounts tracking;  ///< ticks that neither solve nor install a solution
  TickCounts install;   ///< ticks that install a solution computed earlier, without solving
  TickCounts solving;   ///< ticks that build and solve an MPC problem (after the first)
  /// Solving ticks of the same window layout as the previous solve and those of a new one
  /// (another first window step: once per touchdown).
  TickCounts same_layout, new_layout;
  StageCounts same_layout_stages, new_layout_stages;
  long rebuilds = 0;       ///< solving ticks that built their problem anew (MpcBuildCache)
  StageCounts first_tick;  ///< the start-up solve (the first tick)
  TickCounts split;        ///< the adapter's support polygon and CoP/CMP split, every tick
  long failed = 0;
};

LoopCounts run_counted(int m) {
  dynamics::GaitTiming timing;
  timing.swing_time = 1.125;
  timing.transfer_time = 0.375;
  timing.final_transfer_time = 0.5;
  const dynamics::FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25, timing);
  const dynamics::RobotDescription robot = dynamics::escher_like();
  const dynamics::OmegaTrajectory omega = dynamics::plan_omega_trajectory(
      dynamics::ComHeightPlan::from_plan(plan, robot.com_height), plan.duration());
  RecedingHorizonSettings settings;
  settings.weights = table_2_2();
  settings.weights.steps = m;
  RecedingHorizonController ctrl(plan, robot, settings, &omega);
  StageCounts stages;
  ctrl.set_stage_probe(&StageCounts::probe, &stages);
  FixedPolygon support;
  double t_push = 0.0;
  for (const dynamics::Phase& ph : dynamics::timeline(plan)) {
    if (ph.kind == dynamics::PhaseKind::swing && ph.step_index == 2) {
      t_push = 0.5 * (ph.t_begin + ph.t_end);
    }
  }
  const double dt = 0.004;
  const double w = std::sqrt(dynamics::kGravity / robot.com_height);
  Eigen::Vector2d x = 0.5 * (plan.initial_left.position + plan.initial_right.position).head<2>();
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  LoopCounts out;
  const int ticks = static_cast<int>(std::round((plan.duration() + 1.0) / dt));
  for (int i = 0; i <= ticks; ++i) {
    const double t = i * dt;
    const Eigen::Vector3d com(x.x(), x.y(), robot.com_height);
    const Eigen::Vector3d com_velocity(v.x(), v.y(), 0.0);
    const std::size_t records = ctrl.records().size();
    const std::size_t last_first = records > 0 ? ctrl.records().back().first_step : 0;
    const long misses = ctrl.build_cache().layout_misses;
    stages = StageCounts{};
    const long before = g_allocations.load();
    stages.mark = before;
    const ControllerCommand cmd = ctrl.update(t, com, com_velocity);
    const long n = g_allocations.load() - before;
    const bool solved = ctrl.records().size() > records;
    if (solved && !ctrl.records().back().accepted) ++out.failed;
    // The adapter's split of the commanded VRP on the feet in contact (the stance foot while
    // a foot swings, both otherwise), as MpcWalkingController::tick does it.
    dynamics::WalkingObservation obs;
    const SwingFoot swing = ctrl.swing_foot(t);
    const dynamics::FootstepPlan& adjusted = ctrl.plan();
    const std::size_t next = swing.swinging ? swing.step : 0;
    obs.left_foot = adjusted.foot_before(dynamics::Side::left, next);
    obs.right_foot = adjusted.foot_before(dynamics::Side::right, next);
    obs.left_contact = !swing.swinging || adjusted.steps[next].side != dynamics::Side::left;
    obs.right_contact = !swing.swinging || adjusted.steps[next].side != dynamics::Side::right;
    const long split_before = g_allocations.load();
    observed_support(robot, obs, support);
    const CopCmpSplit split = split_vrp(cmd.vrp, support, 0.10);
    if (i > 0) out.split.add(g_allocations.load() - split_before);
    (void)split;
    if (i == 0) out.first_tick = stages;
    if (i > 0) {
      if (solved) {
        out.solving.add(n);
        if (ctrl.build_cache().layout_misses > misses) ++out.rebuilds;
        const bool same = ctrl.records().back().first_step == last_first;
        (same ? out.same_layout : out.new_layout).add(n);
        StageCounts& acc = same ? out.same_layout_stages : out.new_layout_stages;
        for (int k = 0; k < kStages; ++k) {
          const std::size_t s = static_cast<std::size_t>(k);
          acc.total[s] += stages.total[s];
          acc.max_in_one[s] = std::max(acc.max_in_one[s], stages.total[s]);
        }
      } else if (cmd.new_solution) {
        out.install.add(n);
      } else {
        out.tracking.add(n);
      }
    }
    // LIPM x'' = ω²(x − p) + f/m over one period, exact for constant p and f.
    const Eigen::Vector2d f =
        t >= t_push && t < t_push + 0.1 ? Eigen::Vector2d(270.0, 0.0) : Eigen::Vector2d::Zero();
    const Eigen::Vector2d eq = cmd.vrp - f / (robot.mass * w * w);
    const double c = std::cosh(w * dt), s = std::sinh(w * dt);
    const Eigen::Vector2d d = x - eq;
    x = eq + c * d + s / w * v;
    v = w * s * d + c * v;
  }
  std::printf(
      "m = %d: tracking ticks %ld (%ld allocations), install ticks %ld (%ld), solving ticks "
      "%ld (%ld allocations, %.1f per tick on average, at most %ld in one)\n",
      m, out.tracking.ticks, out.tracking.allocations, out.install.ticks, out.install.allocations,
      out.solving.ticks, out.solving.allocations,
      out.solving.ticks > 0 ? static_cast<double>(out.solving.allocations) / out.solving.ticks
                            : 0.0,
      out.solving.max_in_one_tick);
  for (int same = 1; same >= 0; --same) {
    const TickCounts& tc = same ? out.same_layout : out.new_layout;
    const StageCounts& sc = same ? out.same_layout_stages : out.new_layout_stages;
    std::printf("  %s: %ld ticks, %ld allocations;", same ? "same layout" : "new layout", tc.ticks,
                tc.allocations);
    for (int k = 0; k < kStages; ++k) {
      std::printf(" %s %ld (max %ld)", std::string(to_string(static_cast<SolveStage>(k))).c_str(),
                  sc.total[static_cast<std::size_t>(k)],
                  sc.max_in_one[static_cast<std::size_t>(k)]);
    }
    std::printf("\n");
  }
  std::printf("  problems built anew after the first tick: %ld\n  first tick:", out.rebuilds);
  for (int k = 0; k < kStages; ++k) {
    std::printf(" %s %ld", std::string(to_string(static_cast<SolveStage>(k))).c_str(),
                out.first_tick.total[static_cast<std::size_t>(k)]);
  }
  std::printf("\n");
  std::printf("  split_vrp: %ld ticks, %ld allocations\n", out.split.ticks, out.split.allocations);
  return out;
}

// The checks every solve repeats on valid input (the plan and the robot in build_problem, the
// MIQCP in the branch and bound and in the interior point) allocate nothing: their messages
// are composed only on failure, and the symmetry and definiteness checks of P read its
// entries in place. An invalid input is still refused with the field named.
TEST(RecedingHorizonAlloc, PassingValidationsDoNotAllocate) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  dynamics::GaitTiming timing;
  timing.swing_time = 1.125;
  timing.transfer_time = 0.375;
  timing.final_transfer_time = 0.5;
  const dynamics::FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25, timing);
  const dynamics::RobotDescription robot = dynamics::escher_like();
  MpcInput in;
  in.plan = plan;
  in.robot = robot;
  in.time = 0.1;
  in.dcm = 0.5 * (plan.initial_left.position + plan.initial_right.position).head<2>();
  MpcWeights weights = table_2_2();
  weights.steps = 2;
  const MpcProblem mp = build_problem(in, weights);
  ASSERT_GT(mp.problem.P.nonZeros(), 0);
  const long before = g_allocations.load();
  plan.validate();
  robot.validate();
  mp.problem.validate();
  EXPECT_EQ(g_allocations.load() - before, 0);

  dynamics::FootstepPlan bad_plan = plan;
  bad_plan.steps[3].swing_time = -1.0;
  try {
    bad_plan.validate();
    ADD_FAILURE() << "a negative swing time was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("steps[3].swing_time"), std::string::npos) << e.what();
  }
  dynamics::RobotDescription bad_robot = robot;
  bad_robot.cmp_margin_plan_inversion = -0.1;
  try {
    bad_robot.validate();
    ADD_FAILURE() << "a negative CMP margin was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("robot.cmp_margin_plan_inversion"), std::string::npos)
        << e.what();
  }
  // P = [1 0.5; 0 1] stores one off-diagonal triangle only.
  miqp::Problem asymmetric;
  asymmetric.P.resize(2, 2);
  asymmetric.P.insert(0, 0) = 1.0;
  asymmetric.P.insert(0, 1) = 0.5;
  asymmetric.P.insert(1, 1) = 1.0;
  asymmetric.P.makeCompressed();
  asymmetric.q = Eigen::VectorXd::Zero(2);
  asymmetric.A.resize(0, 2);
  asymmetric.b.resize(0);
  try {
    asymmetric.validate();
    ADD_FAILURE() << "an asymmetric P was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("symmetric"), std::string::npos) << e.what();
  }
}

// Every control tick between solves (the DCM tracking law 2.14 and the momentum rate 2.15 on
// the solution in effect), including those that install a solution computed earlier, at a
// touchdown or in a new phase, allocates nothing. The ticks that build and solve a problem
// still allocate (the problem data, the branch-and-bound setup and search, the decoded
// solution); the test prints their counts (docs/mpc.md).
TEST(RecedingHorizonAlloc, TicksBetweenSolvesDoNotAllocate) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  for (int m : {1, 2, 4}) {
    const LoopCounts c = run_counted(m);
    EXPECT_EQ(c.failed, 0) << "m = " << m;
    EXPECT_GT(c.solving.ticks, 100) << "m = " << m;
    EXPECT_GT(c.install.ticks, 50) << "m = " << m;
    EXPECT_GT(c.tracking.ticks, 1000) << "m = " << m;
    EXPECT_EQ(c.tracking.allocations, 0) << "m = " << m;
    EXPECT_EQ(c.install.allocations, 0) << "m = " << m;
  }
}

// The solving ticks after the first, stage by stage (the controller's stage probe), on ticks
// of the same window layout as the previous solve and on those of a new one (once per
// touchdown, and near the plan's end with fewer window steps). At the first solve the
// controller builds the problem of every later layout, runs its branch-and-bound once and
// sizes the solution buffers for the longest window (docs/mpc.md), so no later problem is
// built anew: a new layout's tick writes the landed stance foot's pose into the kept rows
// and recomputes the plan's timeline and VRP table in place. Every stage of the MPC's own
// (input, build, candidate, decode, record) and the adapter's support polygon and CoP/CMP split
// then allocate nothing on every tick, and so do the branch-and-bound's setup, the candidate and
// the search (miqp/: its node pool, relaxations and the re-optimized candidate's substituted
// problem are kept), so every whole solving tick after the first allocates nothing.
TEST(RecedingHorizonAlloc, SolvingTicksAfterTheFirstAllocateNothing) {
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan";
  for (int m : {1, 2, 4}) {
    const LoopCounts c = run_counted(m);
    ASSERT_EQ(c.failed, 0) << "m = " << m;
    // Five touchdowns of six steps: five new layouts, the rest of the same layout.
    EXPECT_EQ(c.new_layout.ticks, 5) << "m = " << m;
    EXPECT_GT(c.same_layout.ticks, 100) << "m = " << m;
    EXPECT_EQ(c.rebuilds, 0) << "m = " << m;
    EXPECT_EQ(c.split.allocations, 0) << "m = " << m;
    for (const StageCounts* s : {&c.same_layout_stages, &c.new_layout_stages}) {
      const char* what = s == &c.same_layout_stages ? "same layout" : "new layout";
      EXPECT_EQ(s->at(SolveStage::input), 0) << "m = " << m << ", " << what;
      EXPECT_EQ(s->at(SolveStage::build), 0) << "m = " << m << ", " << what;
      EXPECT_EQ(s->at(SolveStage::bnb_setup), 0) << "m = " << m << ", " << what;
      EXPECT_EQ(s->at(SolveStage::candidate), 0) << "m = " << m << ", " << what;
      EXPECT_EQ(s->at(SolveStage::decode), 0) << "m = " << m << ", " << what;
      EXPECT_EQ(s->at(SolveStage::record), 0) << "m = " << m << ", " << what;
      EXPECT_EQ(s->at(SolveStage::bnb_search), 0) << "m = " << m << ", " << what;
    }
    EXPECT_EQ(c.solving.allocations, 0) << "m = " << m;
  }
}

}  // namespace
}  // namespace fmpc::mpc
