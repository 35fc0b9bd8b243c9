// Tests of single MPC plans (dissertation 2.6.1, Table 2.1) and of the exact-rotation polish.
#include <gtest/gtest.h>

#include <cmath>

#include "fmpc/mpc/mpc_problem.hpp"
#include "fmpc/mpc/polish.hpp"
#include "fmpc/reachability/two_circle.hpp"

namespace fmpc::mpc {
namespace {

dynamics::GaitTiming slow_timing() {
  dynamics::GaitTiming t;
  t.swing_time = 1.125;
  t.transfer_time = 0.375;
  t.final_transfer_time = 0.375;
  return t;
}

// Starts on the nominal plan's reverse-time DCM at t (at rest at t = 0).
MpcInput nominal_input(const dynamics::FootstepPlan& plan, double t, const MpcWeights& w) {
  MpcInput in;
  in.plan = plan;
  in.robot = dynamics::escher_like();
  in.time = t;
  in.dcm = 0.5 * (plan.initial_left.position + plan.initial_right.position).head<2>();
  const MpcProblem probe = build_problem(in, w);
  const MpcSolution nominal = decode(probe, probe.nominal_point());
  in.dcm = nominal.dcm_reference().col(0);
  const double omega = std::sqrt(dynamics::kGravity / in.robot.com_height);
  in.dcm_velocity = omega * (in.dcm - nominal.vrp_reference().col(0));
  return in;
}

// Figures 2.9, 2.10: undisturbed straight walking with the Table 2.1 weights moves the steps
// laterally inward (toward the walking line), and by a bounded amount.
TEST(Table21Plans, StraightPlansMoveStepsLaterallyInward) {
  const dynamics::FootstepPlan plan = dynamics::straight_walking(4, 0.2, 0.25, slow_timing());
  for (const int row : {1, 2}) {
    const MpcWeights w = table_2_1(row);
    const MpcProblem mp = build_problem(nominal_input(plan, 0.0, w), w);
    const MpcSolution sol = solve(mp);
    ASSERT_EQ(sol.status, miqp::MipStatus::optimal) << "plan " << row;
    ASSERT_EQ(sol.steps.size(), static_cast<std::size_t>(row == 1 ? 2 : 4));
    for (std::size_t i = 0; i < sol.steps.size(); ++i) {
      const double y_nom = mp.nominal_steps[i].y();
      const double y = sol.steps[i].y();
      // Inward: toward y = 0 (the walking line), not across it.
      EXPECT_LT(std::abs(y), std::abs(y_nom) - 1e-3) << "plan " << row << " step " << i;
      EXPECT_GT(y * y_nom, 0.0);
      // "Slightly": a few centimetres, mostly lateral (Figures 2.9, 2.10).
      EXPECT_LT((sol.steps[i] - mp.nominal_steps[i]).norm(), 0.07);
      EXPECT_LT(std::abs(sol.steps[i].x() - mp.nominal_steps[i].x()), 0.03);
    }
  }
  // Lower R_f (plan 2) moves the first step at least as much as plan 1.
  const MpcWeights w1 = table_2_1(1), w2 = table_2_1(2);
  const MpcSolution s1 = solve(build_problem(nominal_input(plan, 0.0, w1), w1));
  const MpcSolution s2 = solve(build_problem(nominal_input(plan, 0.0, w2), w2));
  EXPECT_GE(std::abs(s2.steps[0].y() - 0.125), std::abs(s1.steps[0].y() - 0.125) - 1e-3);
}

// With the accelerations eliminated the decoded DCM must still be the exact zero-order-hold
// solution of ξ'' = u (the A, B of 2.17 are exact for a constant u): integrated here in closed
// form from the decoded accelerations, and the VRP of 2.18 with the time-varying C_k.
TEST(Table21Plans, DecodedDcmIsTheExactZeroOrderHoldSolution) {
  const dynamics::FootstepPlan plan = dynamics::straight_walking(4, 0.2, 0.25, slow_timing());
  MpcWeights w = table_2_1(1);
  MpcInput in = nominal_input(plan, 0.3, w);
  in.dcm += Eigen::Vector2d(0.03, -0.02);
  const MpcProblem mp = build_problem(in, w);
  const MpcSolution sol = solve(mp);
  ASSERT_EQ(sol.status, miqp::MipStatus::optimal);
  for (int axis = 0; axis < 2; ++axis) {
    double xi = in.dcm[axis], v = in.dcm_velocity[axis];
    for (int k = 0; k < mp.samples; ++k) {
      const double u = sol.accelerations()(k, axis);
      xi += v * mp.dt + 0.5 * u * mp.dt * mp.dt;
      v += u * mp.dt;
      EXPECT_NEAR(sol.dcm()(axis, k + 1), xi, 1e-9);
      EXPECT_NEAR(sol.dcm_velocity()(axis, k + 1), v, 1e-9);
      const double om = mp.omega()[k + 1], od = mp.omega_dot()[k + 1];
      EXPECT_NEAR(sol.vrp()(axis, k + 1), xi - om / (om * om - od) * v, 1e-9);
    }
  }
}

// Turning (Figure 2.11 style, 3 steps of the plan 3 row): every returned step is inside both
// discs of its stance foot's lens rotated by the stance (c, s); the piecewise (c, s) is within the
// approximation bound; the exact-rotation polish converges, satisfies cos/sin exactly and moves
// the optimum by a small amount.
TEST(Table21Plans, TurningPlanStepsAreReachableAndThePolishIsClose) {
  dynamics::FootstepPlan plan = dynamics::turning_walking(8, 0.2, 0.25, 0.2, slow_timing());
  MpcWeights w = table_2_1(3);
  w.steps = 3;
  MpcInput in = nominal_input(plan, 0.0, w);
  in.dcm += Eigen::Vector2d(0.04, 0.05);  // a disturbance, so reach and yaws matter
  const MpcProblem mp = build_problem(in, w);
  const MpcSolution sol = solve(mp);
  ASSERT_EQ(sol.status, miqp::MipStatus::optimal);
  const dynamics::RobotDescription robot = dynamics::escher_like();
  for (std::size_t i = 0; i < mp.steps.size(); ++i) {
    const std::size_t j = mp.steps[i].plan_index;
    const reachability::TwoCircleReach reach =
        reachability::two_circle_reach(reach_limits(robot, plan.steps[j].side));
    Eigen::Vector2d stance;
    double c = 1.0, s = 0.0;
    if (i == 0) {
      const dynamics::FootPose f = plan.foot_before(dynamics::opposite(plan.steps[j].side), j);
      stance = f.position.head<2>();
      c = std::cos(f.yaw);
      s = std::sin(f.yaw);
    } else {
      stance = sol.steps[i - 1];
      c = sol.x[mp.steps[i - 1].c];
      s = sol.x[mp.steps[i - 1].s];
      EXPECT_LE(std::abs(c - std::cos(sol.yaws[i - 1])), mp.sin_cos[i - 1].max_cos_error() + 1e-9);
      EXPECT_LE(std::abs(s - std::sin(sol.yaws[i - 1])), mp.sin_cos[i - 1].max_sin_error() + 1e-9);
    }
    Eigen::Matrix2d R;
    R << c, -s, s, c;
    for (const Eigen::Vector2d& centre : reach.centres) {
      EXPECT_LE((sol.steps[i] - (stance + R * centre)).norm(), reach.radius + 1e-6) << "step " << i;
    }
  }
  const PolishResult pol = polish_exact_rotation(mp, sol);
  ASSERT_TRUE(pol.success) << pol.status;
  EXPECT_LT(pol.max_trig_error_after, 1e-7);
  EXPECT_LT(pol.max_cone_violation, 1e-6);
  // The piecewise approximation error (< 0.01 in c, s) moves the optimum by millimetres.
  EXPECT_LT(pol.max_step_change, 0.01);
  EXPECT_LT(pol.max_yaw_change, 0.02);
  EXPECT_LT(std::abs(pol.objective_exact - pol.objective_piecewise),
            0.02 * std::max(1.0, std::abs(pol.objective_piecewise)));
  std::printf(
      "polish: objective %.6g -> %.6g, max step change %.2e m, yaw change %.2e rad, "
      "trig error %.2e -> %.2e, %d iterations\n",
      pol.objective_piecewise, pol.objective_exact, pol.max_step_change, pol.max_yaw_change,
      pol.max_trig_error_before, pol.max_trig_error_after, pol.iterations);
}

}  // namespace
}  // namespace fmpc::mpc
