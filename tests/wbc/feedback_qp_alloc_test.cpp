// No heap allocation per control tick after the first: plan-inversion map into a presized
// buffer plus the feedback QP set up again and warm-started (same counter technique as
// tests/miqp/active_set_alloc_test.cpp: operator new and glibc's malloc entry points).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <random>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/reachability/polygon.hpp"
#include "fmpc/wbc/feedback_qp.hpp"
#include "fmpc/wbc/plan_inversion.hpp"

#include "support/allocation_counter.hpp"

namespace fmpc::wbc {
namespace {

#define SKIP_WITHOUT_COUNTER() \
  if (!FMPC_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counter disabled under ASan"

TEST(FeedbackQpAlloc, CounterSeesAllocations) {
  SKIP_WITHOUT_COUNTER();
  const long before = g_allocations.load();
  Eigen::VectorXd v(500);
  v.setZero();
  auto p = std::make_unique<int>(2);
  EXPECT_GE(g_allocations.load(), before + 2);
  EXPECT_EQ(v.sum() + *p, 2.0);
}

TEST(FeedbackQpAlloc, TickDoesNotAllocate) {
  SKIP_WITHOUT_COUNTER();
  const dynamics::FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25);
  const dynamics::IcpPlanner planner(plan, dynamics::IcpPlannerSettings{});
  const PlanInversion inversion(plan, planner);
  for (const bool slack : {true, false}) {
    FeedbackQpSettings s;
    s.num_steps = 2;
    s.use_slack = slack;
    IcpFeedbackQp qp(s);
    const auto foot = reachability::ConvexPolygon::rectangle(-0.1, 0.1, -0.05, 0.05);
    const auto cop = foot.shrink(0.01), cmp = foot.expand(0.05);
    const auto reach = reachability::ConvexPolygon::rectangle(-0.3, 0.3, -0.3, 0.3);
    qp.set_support(cop.A(), cop.b(), cmp.A(), cmp.b());
    FeedbackInput in;
    in.nominal_steps.resize(2, 2);
    in.gamma.resize(2);
    StepAdjustmentMap map;
    map.gamma.resize(2);
    const auto region = reach.transformed(plan.steps[2].position.head<2>(), 0.0);
    qp.set_step_region(0, region.A(), region.b());
    std::mt19937 rng(5);
    std::normal_distribution<double> N(0.0, 0.05);
    const double t0 = planner.swing_start(2);
    long before = 0;
    int solved = 0;
    for (int tick = 0; tick < 200; ++tick) {
      if (tick == 1) before = g_allocations.load();  // the first tick may size buffers
      const double t = t0 + 0.006 * (tick % 150);    // swing of step 2, transfer and swing of 3
      inversion.map(t, 2, 2, map);
      in.gamma = map.gamma;
      in.b = map.b;
      in.nominal_steps.row(0) = plan.steps[2].position.head<2>().transpose();
      in.nominal_steps.row(1) = plan.steps[3].position.head<2>().transpose();
      const Eigen::Vector2d ref = map.gamma[0] * in.nominal_steps.row(0).transpose() +
                                  map.gamma[1] * in.nominal_steps.row(1).transpose() + map.b;
      in.dcm = ref + Eigen::Vector2d(N(rng), N(rng));
      in.cmp_ref = plan.steps[1].position.head<2>();
      solved += qp.solve(in).status == miqp::Status::solved;
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << (slack ? "slack" : "no slack");
    EXPECT_GT(solved, 150);
  }
}

}  // namespace
}  // namespace fmpc::wbc
