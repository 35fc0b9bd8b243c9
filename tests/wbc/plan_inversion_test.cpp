// Plan-inversion step adjustment (3.14-3.21) against the dynamics ICP planner, which is the
// independent reference: the planner is rebuilt with perturbed steps and its reference compared
// with Γ·Δ (the map is affine, so the comparison is exact up to rounding for any Δ).

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/wbc/plan_inversion.hpp"
#include "fmpc/wbc/simple_adjustment.hpp"

namespace fmpc::wbc {
namespace {

using dynamics::FootstepPlan;
using dynamics::IcpPlanner;
using dynamics::IcpPlannerSettings;

FootstepPlan walking_plan() {
  dynamics::GaitTiming timing;
  timing.swing_time = 0.7;
  timing.transfer_time = 0.25;
  FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25, timing);
  plan.steps[2].yaw = 0.2;  // a turned foot: its CMP offsets rotate, Γ stays scalar
  plan.steps[3].transfer_time = 0.4;
  return plan;
}

// Times spread over the whole plan, including every transfer, swing, blend and the final rest.
std::vector<double> sample_times(const IcpPlanner& planner) {
  std::vector<double> ts;
  for (double t = 0.013; t < planner.duration() + 0.3; t += 0.037) ts.push_back(t);
  return ts;
}

Eigen::Vector2d evaluate(const StepAdjustmentMap& m, const FootstepPlan& plan, std::size_t first) {
  Eigen::Vector2d xi = m.b;
  for (Eigen::Index i = 0; i < m.gamma.size(); ++i) {
    xi += m.gamma[i] * plan.steps[first + static_cast<std::size_t>(i)].position.head<2>();
  }
  return xi;
}

TEST(PlanInversion, NominalStepsReproduceThePlannerReference) {
  const FootstepPlan plan = walking_plan();
  const IcpPlanner planner(plan, IcpPlannerSettings{});
  const PlanInversion inversion(plan, planner);
  for (const double t : sample_times(planner)) {
    for (const auto& [first, count] :
         {std::pair<std::size_t, std::size_t>{0, 6}, {2, 2}, {5, 1}, {3, 0}}) {
      const StepAdjustmentMap m = inversion.map(t, first, count);
      const Eigen::Vector2d expected = planner.sample(t).dcm;
      EXPECT_LT((evaluate(m, plan, first) - expected).norm(), 1e-12)
          << "t = " << t << " first = " << first << " count = " << count;
    }
  }
}

TEST(PlanInversion, MultipliersEqualPlannerResponseToPerturbedSteps) {
  const FootstepPlan plan = walking_plan();
  IcpPlannerSettings settings;
  settings.heel_toe_blend = 0.12;
  const IcpPlanner planner(plan, settings);
  const PlanInversion inversion(plan, planner);
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 0.1);
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    FootstepPlan moved = plan;
    const Eigen::Vector2d delta(N(rng), N(rng));
    moved.steps[k].position.head<2>() += delta;
    const IcpPlanner moved_planner(moved, settings);
    int nonzero = 0;
    for (const double t : sample_times(planner)) {
      const StepAdjustmentMap m = inversion.map(t, 0, plan.steps.size());
      const Eigen::Vector2d response = moved_planner.sample(t).dcm - planner.sample(t).dcm;
      EXPECT_LT((response - m.gamma[static_cast<Eigen::Index>(k)] * delta).norm(), 1e-12)
          << "step " << k << " t = " << t;
      if (std::abs(m.gamma[static_cast<Eigen::Index>(k)]) > 1e-3) ++nonzero;
    }
    EXPECT_GT(nonzero, 5) << "step " << k << " never influences the reference";
  }
}

TEST(PlanInversion, AllStepsMovedTogetherInSingleAndDoubleSupport) {
  const FootstepPlan plan = walking_plan();
  const IcpPlanner planner(plan, IcpPlannerSettings{});
  const PlanInversion inversion(plan, planner);
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0.0, 0.05);
  FootstepPlan moved = plan;
  std::vector<Eigen::Vector2d> deltas;
  for (std::size_t k = 2; k < 5; ++k) {
    deltas.emplace_back(N(rng), N(rng));
    moved.steps[k].position.head<2>() += deltas.back();
  }
  const IcpPlanner moved_planner(moved, IcpPlannerSettings{});
  // Middle of step 2's transfer (double support) and of its swing (single support).
  const double t_ds = 0.5 * (planner.transfer_start(2) + planner.swing_start(2));
  const double t_ss = 0.5 * (planner.swing_start(2) + planner.transfer_start(3));
  for (const double t : {t_ds, t_ss}) {
    const StepAdjustmentMap m = inversion.map(t, 2, 3);
    Eigen::Vector2d predicted = Eigen::Vector2d::Zero();
    for (Eigen::Index i = 0; i < 3; ++i) predicted += m.gamma[i] * deltas[static_cast<size_t>(i)];
    const Eigen::Vector2d response = moved_planner.sample(t).dcm - planner.sample(t).dcm;
    EXPECT_LT((response - predicted).norm(), 1e-12) << "t = " << t;
    EXPECT_GT(predicted.norm(), 1e-4);
  }
}

// With one CMP per foot and no heel-to-toe blend, moving every remaining step by Δ moves the
// swing-phase reference by exactly the simple adjustment's γΔ (3.26).
TEST(PlanInversion, AgreesWithSimpleAdjustmentForConstantCmp) {
  const FootstepPlan plan = walking_plan();
  IcpPlannerSettings settings;
  settings.heel_cmp_x = settings.toe_cmp_x = 0.01;
  settings.heel_toe_blend = 0.0;
  const IcpPlanner planner(plan, settings);
  const PlanInversion inversion(plan, planner);
  const std::size_t n = plan.steps.size();
  for (std::size_t i = 0; i + 2 < n; ++i) {
    const double t0 = planner.swing_start(i), t1 = planner.transfer_start(i + 1);
    for (const double frac : {0.1, 0.5, 0.9}) {
      const double t = t0 + frac * (t1 - t0);
      const StepAdjustmentMap m = inversion.map(t, i, n - i);
      SimpleAdjustmentInput in;
      in.omega = settings.omega;
      in.remaining_swing = t1 - t;
      in.next_transfer = planner.step_durations(i + 1).transfer();
      in.transfer_split = settings.transfer_split;
      EXPECT_NEAR(m.gamma.sum(), simple_step_multiplier(in), 1e-13) << "step " << i;
    }
  }
}

TEST(PlanInversion, RejectsRangeBeyondPlan) {
  const FootstepPlan plan = walking_plan();
  const IcpPlanner planner(plan, IcpPlannerSettings{});
  const PlanInversion inversion(plan, planner);
  EXPECT_THROW(inversion.map(0.5, 4, 3), std::invalid_argument);
  EXPECT_NO_THROW(inversion.map(0.5, 4, 2));
}

}  // namespace
}  // namespace fmpc::wbc
