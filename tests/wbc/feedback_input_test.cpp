// Planner-to-QP glue: upcoming step, zero error gives zero adjustment end to end for both
// models, the simple γ equals the plan-inversion multipliers for a constant CMP.

#include <gtest/gtest.h>

#include <stdexcept>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/reachability/polygon.hpp"
#include "fmpc/wbc/feedback_input.hpp"

namespace fmpc::wbc {
namespace {

using dynamics::IcpPlanner;
using dynamics::IcpPlannerSettings;

dynamics::FootstepPlan plan() { return dynamics::straight_walking(5, 0.3, 0.25); }

TEST(FeedbackInput, UpcomingStepFollowsTouchdowns) {
  const auto p = plan();
  const IcpPlanner planner(p, IcpPlannerSettings{});
  for (std::size_t i = 0; i < planner.step_count(); ++i) {
    EXPECT_EQ(upcoming_step(planner, planner.transfer_start(i) + 0.01), i);
    EXPECT_EQ(upcoming_step(planner, planner.swing_start(i) + 0.01), i);
  }
  EXPECT_EQ(upcoming_step(planner, planner.duration() - 0.01), planner.step_count());
  EXPECT_EQ(to_string(StepAdjustmentModel::plan_inversion), "plan_inversion");
}

TEST(FeedbackInput, ZeroErrorGivesZeroAdjustmentForBothModels) {
  const auto p = plan();
  const IcpPlanner planner(p, IcpPlannerSettings{});
  const PlanInversion inversion(p, planner);
  const auto foot = reachability::ConvexPolygon::rectangle(-0.1, 0.1, -0.05, 0.05);
  for (const StepAdjustmentModel model :
       {StepAdjustmentModel::simple, StepAdjustmentModel::plan_inversion}) {
    FeedbackQpSettings s;
    s.num_steps = model == StepAdjustmentModel::simple ? 1 : 2;
    IcpFeedbackQp qp(s);
    FeedbackInput in;
    StepAdjustmentMap scratch;
    for (double t = planner.swing_start(1) + 0.05; t < planner.swing_start(3); t += 0.1) {
      const std::size_t i = upcoming_step(planner, t);
      const Eigen::Vector2d dcm = planner.sample(t).dcm;
      if (model == StepAdjustmentModel::simple) {
        simple_input(planner, p.steps[i].position.head<2>(), t, 1.0, dcm, in);
      } else {
        plan_inversion_input(inversion, planner, t, i, 2, dcm, scratch, in);
      }
      // A support polygon around the reference CMP (which must lie in it).
      const auto support = foot.transformed(in.cmp_ref, 0.0);
      qp.set_support(support.A(), support.b(), support.A(), support.b());
      qp.reset();
      const FeedbackOutput& out = qp.solve(in);
      ASSERT_EQ(out.status, miqp::Status::solved);
      EXPECT_LT(out.cop_feedback.norm() + out.angular.norm(), 1e-10) << to_string(model);
      EXPECT_LT((out.steps - in.nominal_steps).norm(), 1e-10) << to_string(model);
      EXPECT_LT((out.cmp - planner.sample(t).cmp).norm(), 1e-10) << to_string(model);
    }
  }
}

TEST(FeedbackInput, SimpleGammaEqualsPlanInversionForConstantCmp) {
  const auto p = plan();
  IcpPlannerSettings settings;
  settings.heel_cmp_x = settings.toe_cmp_x = 0.0;
  settings.heel_toe_blend = 0.0;
  const IcpPlanner planner(p, settings);
  const PlanInversion inversion(p, planner);
  FeedbackInput simple, inverted;
  StepAdjustmentMap scratch;
  for (std::size_t i = 1; i + 2 < p.steps.size(); ++i) {
    const double t = 0.5 * (planner.swing_start(i) + planner.transfer_start(i + 1));
    const Eigen::Vector2d dcm = planner.sample(t).dcm;
    simple_input(planner, p.steps[i].position.head<2>(), t, 1.0, dcm, simple);
    plan_inversion_input(inversion, planner, t, i, p.steps.size() - i, dcm, scratch, inverted);
    EXPECT_NEAR(simple.gamma[0], inverted.gamma.sum(), 1e-13) << "step " << i;
    EXPECT_LT((simple.cmp_ref - inverted.cmp_ref).norm(), 1e-12);
  }
}

TEST(FeedbackInput, SimpleInputNeedsAStepLeft) {
  const auto p = plan();
  const IcpPlanner planner(p, IcpPlannerSettings{});
  FeedbackInput in;
  EXPECT_THROW(simple_input(planner, Eigen::Vector2d::Zero(), planner.duration() - 0.01, 1.0,
                            Eigen::Vector2d::Zero(), in),
               std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::wbc
