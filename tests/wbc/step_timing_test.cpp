// Step-timing optimization for a maximum knee bend (chapter 4): the feasibility band against a
// brute-force search over hip heights, the QP loop against NLopt on the same problem, a bound
// that already holds, and the adjusted timing checked by an independent geometric computation on
// a CoM integrated from the planner's ICP.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/icp_planner.hpp"
#include "fmpc/dynamics/robot.hpp"
#include "fmpc/wbc/step_timing.hpp"
#include "support/step_timing_checks.hpp"

namespace fmpc::wbc {
namespace {

using dynamics::IcpPlanner;
using dynamics::IcpPlannerSettings;
using fmpc_test::atlas_leg;
using fmpc_test::integrated_touchdown_com;

dynamics::FootstepPlan slow_plan(double step_length) {
  return dynamics::straight_walking(3, step_length, 0.25, fmpc_test::slow_gait());
}

IcpPlannerSettings planner_settings() {
  return IcpPlannerSettings::for_robot(dynamics::atlas_like());
}

// Largest knee bend of the two legs (each from the knee's interior angle by the law of cosines)
// minimised over hip heights on a fine grid; hips ±hw across y; both ankles at height 0.
// Infinity when no height reaches both ankles with at most `max_length`.
double brute_force_knee_bend(const LegGeometry& leg, const Eigen::Vector2d& com,
                             const Eigen::Vector2d& left_ankle, const Eigen::Vector2d& right_ankle,
                             double min_bend) {
  const double a = leg.thigh, b = leg.shank;
  const double max_length = std::sqrt(a * a + b * b + 2 * a * b * std::cos(min_bend));
  const Eigen::Vector2d hip_l = com + Eigen::Vector2d(0, leg.hip_half_width);
  const Eigen::Vector2d hip_r = com - Eigen::Vector2d(0, leg.hip_half_width);
  const double dl = (hip_l - left_ankle).norm(), dr = (hip_r - right_ankle).norm();
  double best = std::numeric_limits<double>::infinity();
  for (double h = 0.0; h <= max_length; h += 5e-6) {
    double worst = 0.0;
    bool ok = true;
    for (double d : {dl, dr}) {
      const double L = std::hypot(d, h);
      if (L > max_length) {
        ok = false;
        break;
      }
      const double interior =
          std::acos(std::clamp((a * a + b * b - L * L) / (2 * a * b), -1.0, 1.0));
      worst = std::max(worst, std::numbers::pi - interior);
    }
    if (ok) best = std::min(best, worst);
  }
  return best;
}

TEST(StepTiming, LegLengthAndKneeBendAreInverse) {
  const LegGeometry leg = atlas_leg();
  EXPECT_NEAR(leg_length(leg, 0.0), leg.thigh + leg.shank, 1e-15);
  EXPECT_NEAR(leg_length(leg, std::numbers::pi), leg.shank - leg.thigh, 1e-12);
  for (double th : {0.1, 0.4, 0.8, 1.2, 2.0}) {
    EXPECT_NEAR(knee_bend_from_length(leg, leg_length(leg, th)), th, 1e-9);
  }
}

TEST(StepTiming, FeasibilityBandMatchesBruteForceOverHipHeights) {
  const LegGeometry leg = atlas_leg();
  const KneeBounds bounds{0.5, 0.05};
  dynamics::FootPose trail, lead;  // right foot trailing, left foot landing 0.45 m ahead
  trail.position = {0.0, -0.13, 0.0};
  lead.position = {0.45, 0.12, 0.0};
  const FeasibilityRegion r = feasibility_region(leg, bounds, trail, dynamics::Side::right, lead);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-0.1, 0.55), uy(-0.2, 0.2);
  int inside = 0, outside = 0;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector2d com(ux(rng), uy(rng));
    const double bf = brute_force_knee_bend(leg, com, lead.position.head<2>(),
                                            trail.position.head<2>(), bounds.min_bend);
    const double closed = r.required_knee_bend(leg, com);
    if (std::isfinite(bf)) {
      ASSERT_TRUE(std::isfinite(closed));
      EXPECT_NEAR(closed, bf, 2e-4) << com.transpose();
    }
    // Inside the band ⇔ some height keeps both knees within the bounds (away from the edge).
    if (std::isfinite(bf) && std::abs(bf - bounds.max_bend) > 1e-3) {
      EXPECT_EQ(r.contains(com), bf < bounds.max_bend) << com.transpose();
      (bf < bounds.max_bend ? inside : outside)++;
    }
    // Δx∥ moves the CoM onto the band's edge along the axis.
    const double dx = r.required_adjustment(com);
    if (dx != 0.0) {
      EXPECT_NEAR(std::abs(r.along(com + dx * r.axis)), r.half_width, 1e-12);
    }
  }
  EXPECT_GT(inside, 3);
  EXPECT_GT(outside, 3);
}

TEST(StepTiming, TouchdownComIsTheIntegratedCom) {
  const auto plan = slow_plan(0.4);
  IcpPlanner planner(plan, planner_settings());
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_LT((touchdown_com(planner, i) - integrated_touchdown_com(planner, i)).norm(), 1e-7);
  }
}

TEST(StepTiming, QpLoopAndNloptAgree) {
  const LegGeometry leg = atlas_leg();
  for (const auto& [length, bend] :
       {std::pair{0.2, 0.2}, std::pair{0.4, 0.4}, std::pair{0.6, 0.6}}) {
    const auto plan = slow_plan(length);
    TimingSettings s;
    s.knee.max_bend = bend;
    IcpPlanner p1(plan, planner_settings()), p2(plan, planner_settings()),
        p3(plan, planner_settings());
    const TimingResult qp = optimize_step_timing(p1, plan, leg, 0, s);
    const TimingResult nl = solve_step_timing_nlopt(p2, plan, leg, 0, s);
    s.solver = TimingQpSolver::ipm;
    const TimingResult ipm = optimize_step_timing(p3, plan, leg, 0, s);
    ASSERT_EQ(qp.status, TimingStatus::converged) << length;
    ASSERT_EQ(nl.status, TimingStatus::converged) << length << " " << nl.message;
    ASSERT_EQ(ipm.status, TimingStatus::converged) << length;
    EXPECT_GT(qp.required, 0.01);  // a real adjustment
    EXPECT_NEAR(qp.achieved, qp.required, 1e-6);
    EXPECT_LT((qp.timing - nl.timing).cwiseAbs().maxCoeff(), 1e-3) << length;
    EXPECT_NEAR(qp.objective, nl.objective, 1e-5 * std::max(1.0, nl.objective)) << length;
    EXPECT_LT((qp.timing - ipm.timing).cwiseAbs().maxCoeff(), 1e-5) << length;
    // Only the selected durations moved.
    for (Eigen::Index k = 0; k < qp.timing.size(); ++k) {
      if (std::find(qp.variables.begin(), qp.variables.end(), k) == qp.variables.end()) {
        EXPECT_EQ(qp.timing[k], qp.initial_timing[k]);
      }
    }
    // The planner is left with the result's timing.
    EXPECT_LT((extended_timing(p1) - qp.timing).norm(), 1e-15);
  }
}

TEST(StepTiming, SatisfiedBoundChangesNothing) {
  const auto plan = slow_plan(0.2);
  IcpPlanner planner(plan, planner_settings());
  const Eigen::VectorXd before = extended_timing(planner);
  TimingSettings s;
  s.knee.max_bend = 0.6;  // the 0.2 m step needs about 0.29 rad
  const TimingResult r = optimize_step_timing(planner, plan, atlas_leg(), 0, s);
  EXPECT_EQ(r.status, TimingStatus::unchanged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.required, 0.0);
  EXPECT_LT(r.initial_knee_bend, 0.6);
  EXPECT_EQ(r.timing, before);
  EXPECT_EQ(extended_timing(planner), before);
  EXPECT_EQ(r.com, r.initial_com);
  const TimingResult n = solve_step_timing_nlopt(planner, plan, atlas_leg(), 0, s);
  EXPECT_EQ(n.status, TimingStatus::unchanged);
  EXPECT_EQ(n.timing, before);
}

TEST(StepTiming, AdjustedTimingSatisfiesTheKneeBoundIndependently) {
  const LegGeometry leg = atlas_leg();
  for (const auto& [length, bend] : {std::pair{0.4, 0.5}, std::pair{0.6, 0.3}}) {
    const auto plan = slow_plan(length);
    IcpPlanner planner(plan, planner_settings());
    const Eigen::Vector2d right0 = plan.initial_right.position.head<2>();
    const Eigen::Vector2d lead = plan.steps[0].position.head<2>();  // left foot lands
    const double before =
        brute_force_knee_bend(leg, integrated_touchdown_com(planner, 0), lead, right0, 0.0);
    EXPECT_GT(before, bend + 0.1) << length;  // the original timing violates the bound
    TimingSettings s;
    s.knee.max_bend = bend;
    const TimingResult r = optimize_step_timing(planner, plan, leg, 0, s);
    ASSERT_EQ(r.status, TimingStatus::converged);
    // Fresh planner from the adjusted timing, CoM integrated from its ICP.
    IcpPlanner check(plan, planner_settings());
    set_extended_timing(check, r.timing);
    const double after =
        brute_force_knee_bend(leg, integrated_touchdown_com(check, 0), lead, right0, 0.0);
    EXPECT_LE(after, bend + 2e-4) << length;
    EXPECT_GE(after, bend - 2e-3) << length;  // on the edge: no more change than needed
  }
}

TEST(StepTiming, FixedGradientLoopReachesASmallAdjustment) {
  // The dissertation's loop (gradient of the original timing kept, 4.24 feedback only) on the
  // 0.2 m step: it reaches the bound, at a different point than the relinearized loop (its QP
  // weighs the durations by the original gradients), with a larger regularization cost.
  const auto plan = slow_plan(0.2);
  TimingSettings s;
  s.knee.max_bend = 0.2;
  s.relinearize = false;
  IcpPlanner p1(plan, planner_settings()), p2(plan, planner_settings());
  const TimingResult fixed = optimize_step_timing(p1, plan, atlas_leg(), 0, s);
  ASSERT_EQ(fixed.status, TimingStatus::converged);
  EXPECT_NEAR(fixed.knee_bend, 0.2, 1e-4);
  EXPECT_GT(fixed.iterations, 2);
  s.relinearize = true;
  const TimingResult newton = optimize_step_timing(p2, plan, atlas_leg(), 0, s);
  ASSERT_EQ(newton.status, TimingStatus::converged);
  EXPECT_GT(fixed.objective, newton.objective);  // the NLP optimum is the relinearized one
}

TEST(StepTiming, RefusesBadInput) {
  const auto plan = slow_plan(0.4);
  IcpPlanner planner(plan, planner_settings());
  TimingSettings s;
  s.knee.max_bend = -0.1;
  EXPECT_THROW(optimize_step_timing(planner, plan, atlas_leg(), 0, s), std::invalid_argument);
  s = TimingSettings{};
  EXPECT_THROW(optimize_step_timing(planner, plan, atlas_leg(), 3, s), std::invalid_argument);
  s.feedback_gain = 2.5;
  EXPECT_THROW(optimize_step_timing(planner, plan, atlas_leg(), 0, s), std::invalid_argument);
  EXPECT_THROW(LegGeometry::from_robot(dynamics::escher_like()), std::invalid_argument);
  dynamics::FootPose a, b;  // both sphere centres in one place: no axis
  b.position = {0.0, 2.0 * atlas_leg().hip_half_width, 0.0};
  EXPECT_THROW(feasibility_region(atlas_leg(), KneeBounds{}, a, dynamics::Side::right, b),
               std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::wbc
