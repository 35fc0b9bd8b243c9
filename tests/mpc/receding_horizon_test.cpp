// Tests of the receding-horizon DCM MPC controller (mpc::RecedingHorizonController) on a
// point-mass LIPM plant written here (x'' = ω²(x − p) + F/m, the commanded VRP applied exactly,
// integrated in closed form over each control period), independent of sim/.
#include "fmpc/mpc/receding_horizon.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace fmpc::mpc {
namespace {

using dynamics::FootstepPlan;

dynamics::GaitTiming push_timing() {
  dynamics::GaitTiming t;
  t.swing_time = 1.125;
  t.transfer_time = 0.375;
  t.final_transfer_time = 0.375;
  return t;
}

struct LoopRun {
  std::vector<ControllerCommand> commands;
  std::vector<double> times;
  std::vector<Eigen::Vector2d> dcm;  // measured DCM at each tick
  Eigen::Vector2d final_dcm = Eigen::Vector2d::Zero();
};

// Closed loop: every `control_dt` the controller's VRP is applied for one period; the LIPM
// x'' = ω²(x − p) + f/m is integrated exactly per axis for constant p and f.
LoopRun simulate(RecedingHorizonController& ctrl, double t_end, double control_dt,
                 const std::function<Eigen::Vector2d(double)>& force = nullptr) {
  const dynamics::RobotDescription robot = dynamics::escher_like();
  const double w = std::sqrt(dynamics::kGravity / robot.com_height);
  const FootstepPlan& plan = ctrl.nominal_plan();
  Eigen::Vector2d x = 0.5 * (plan.initial_left.position + plan.initial_right.position).head<2>();
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  LoopRun run;
  const int ticks = static_cast<int>(std::round(t_end / control_dt));
  for (int i = 0; i <= ticks; ++i) {
    const double t = i * control_dt;
    const ControllerCommand cmd = ctrl.update(t, Eigen::Vector3d(x.x(), x.y(), robot.com_height),
                                              Eigen::Vector3d(v.x(), v.y(), 0.0));
    run.commands.push_back(cmd);
    run.times.push_back(t);
    run.dcm.push_back(x + v / w);
    const Eigen::Vector2d f = force ? force(t) : Eigen::Vector2d::Zero();
    // Equilibrium of the pendulum under (p, f): x* = p − f/(m ω²).
    const Eigen::Vector2d eq = cmd.vrp - f / (robot.mass * w * w);
    const double c = std::cosh(w * control_dt), s = std::sinh(w * control_dt);
    const Eigen::Vector2d d = x - eq;
    x = eq + c * d + s / w * v;
    v = w * s * d + c * v;
  }
  run.final_dcm = x + v / w;
  return run;
}

RecedingHorizonSettings push_settings() {
  RecedingHorizonSettings s;
  s.weights = table_2_2();
  return s;
}

TEST(RecedingHorizon, UndisturbedWalkStaysNearTheNominalStepsAndEndsAtRest) {
  const FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25, push_timing());
  RecedingHorizonController ctrl(plan, dynamics::escher_like(), push_settings());
  const LoopRun run = simulate(ctrl, plan.duration() + 1.0, 0.01);
  long failed = 0;
  for (const SolveRecord& r : ctrl.records()) failed += r.accepted ? 0 : 1;
  EXPECT_EQ(failed, 0);
  EXPECT_GT(ctrl.records().size(), 100u);
  for (const ControllerCommand& c : run.commands) ASSERT_TRUE(c.vrp.allFinite());
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const Eigen::Vector2d d = (ctrl.plan().steps[i].position - plan.steps[i].position).head<2>();
    EXPECT_LT(d.norm(), 0.02) << "step " << i;
  }
  // The robot comes to rest between its final feet.
  const Eigen::Vector2d rest =
      0.5 * (ctrl.plan().steps[4].position + ctrl.plan().steps[5].position).head<2>();
  EXPECT_LT((run.final_dcm - rest).norm(), 0.03);
}

TEST(RecedingHorizon, ForwardPushMovesTheNextStepForwardAndTheRobotRecovers) {
  const FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25, push_timing());
  const std::vector<dynamics::Phase> phases = dynamics::timeline(plan);
  double t_push = 0.0;
  for (const dynamics::Phase& ph : phases) {
    if (ph.kind == dynamics::PhaseKind::swing && ph.step_index == 2) {
      t_push = 0.5 * (ph.t_begin + ph.t_end);
    }
  }
  RecedingHorizonController ctrl(plan, dynamics::escher_like(), push_settings());
  auto force = [&](double t) {
    return (t >= t_push && t < t_push + 0.1) ? Eigen::Vector2d(270.0, 0.0)
                                             : Eigen::Vector2d::Zero();
  };
  const LoopRun run = simulate(ctrl, plan.duration() + 1.5, 0.01, force);
  // Step 3 (the first one planned after the push: step 2 is frozen or nearly landed) or step 2
  // moves forward by several centimetres.
  double forward = 0.0;
  for (std::size_t i = 2; i < 4; ++i) {
    forward = std::max(forward, ctrl.plan().steps[i].position.x() - plan.steps[i].position.x());
  }
  EXPECT_GT(forward, 0.10);
  for (const ControllerCommand& c : run.commands) ASSERT_TRUE(c.vrp.allFinite());
  const Eigen::Vector2d rest =
      0.5 * (ctrl.plan().steps[4].position + ctrl.plan().steps[5].position).head<2>();
  EXPECT_LT((run.final_dcm - rest).norm(), 0.05);
}

// The DCM prediction (2.39) starts each problem closer to the DCM actually reached at its t_0
// than the stale measurement does (dissertation Figure 2.24).
TEST(RecedingHorizon, PredictionEstimatesTheDcmAtTheApplyTime) {
  const FootstepPlan plan = dynamics::straight_walking(6, 0.5, 0.25);
  auto mean_error = [&](bool prediction) {
    RecedingHorizonSettings s = push_settings();
    s.dcm_prediction = prediction;
    RecedingHorizonController ctrl(plan, dynamics::escher_like(), s);
    const double dt = 0.01;
    const LoopRun run = simulate(ctrl, plan.duration(), dt);
    double sum = 0.0;
    int n = 0;
    for (const SolveRecord& r : ctrl.records()) {
      const auto k = static_cast<std::size_t>(std::lround(r.apply_time / dt));
      if (r.request_time == r.apply_time || k >= run.dcm.size()) continue;
      sum += (r.dcm_initial - run.dcm[k]).norm();
      ++n;
    }
    EXPECT_GT(n, 50);
    return sum / n;
  };
  const double with = mean_error(true);
  const double without = mean_error(false);
  EXPECT_LT(with, 0.5 * without);
  EXPECT_LT(with, 0.01);
}

TEST(RecedingHorizon, FailedSolvesKeepThePreviousSolutionAndFiniteCommands) {
  const FootstepPlan plan = dynamics::straight_walking(4, 0.3, 0.25, push_timing());
  RecedingHorizonSettings s = push_settings();
  // Step 2 must land in a region 3 m away: every problem whose window holds it is infeasible.
  s.step_regions.push_back({2, reachability::ConvexPolygon::rectangle(3.0, 3.2, 3.0, 3.2), 0.0});
  RecedingHorizonController ctrl(plan, dynamics::escher_like(), s);
  const LoopRun run = simulate(ctrl, plan.duration(), 0.01);
  long failed = 0, accepted = 0;
  for (const SolveRecord& r : ctrl.records()) {
    if (r.accepted) {
      ++accepted;
      EXPECT_NE(r.first_step, 2u);
    } else {
      ++failed;
      EXPECT_EQ(r.first_step, 2u);
      EXPECT_FALSE(r.failure.empty());
    }
  }
  EXPECT_GT(failed, 5);
  EXPECT_GT(accepted, 5);
  EXPECT_EQ(ctrl.plan().steps[2].position, plan.steps[2].position);
  for (const ControllerCommand& c : run.commands) {
    ASSERT_TRUE(c.vrp.allFinite());
    ASSERT_TRUE(c.momentum_rate.allFinite());
  }
}

TEST(RecedingHorizon, TerrainRegionKeepsAPushedStepOnItsBlock) {
  const FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25, push_timing());
  const std::vector<dynamics::Phase> phases = dynamics::timeline(plan);
  double t_push = 0.0;
  for (const dynamics::Phase& ph : phases) {
    if (ph.kind == dynamics::PhaseKind::swing && ph.step_index == 2) {
      t_push = 0.5 * (ph.t_begin + ph.t_end);
    }
  }
  RecedingHorizonSettings s = push_settings();
  // Step 3 on a 0.4 x 0.3 m block around its nominal position, ankle 0.11 m inside the edges.
  const Eigen::Vector2d p3 = plan.steps[3].position.head<2>();
  s.step_regions.push_back({3,
                            reachability::ConvexPolygon::rectangle(p3.x() - 0.2, p3.x() + 0.2,
                                                                   p3.y() - 0.15, p3.y() + 0.15),
                            0.11});
  RecedingHorizonController ctrl(plan, dynamics::escher_like(), s);
  auto force = [&](double t) {
    return (t >= t_push && t < t_push + 0.1) ? Eigen::Vector2d(270.0, 0.0)
                                             : Eigen::Vector2d::Zero();
  };
  simulate(ctrl, plan.duration(), 0.01, force);
  const Eigen::Vector2d q = ctrl.plan().steps[3].position.head<2>();
  EXPECT_LE(q.x(), p3.x() + 0.09 + 1e-6);
  EXPECT_GE(q.x(), p3.x() - 0.09 - 1e-6);
  EXPECT_LE(std::abs(q.y() - p3.y()), 0.04 + 1e-6);
}

TEST(RecedingHorizon, SwingFootIsContinuousAndLandsOnTheAdjustedStep) {
  const FootstepPlan plan = dynamics::straight_walking(6, 0.3, 0.25, push_timing());
  const std::vector<dynamics::Phase> phases = dynamics::timeline(plan);
  double t_push = 0.0;
  double touchdown = 0.0;
  for (const dynamics::Phase& ph : phases) {
    if (ph.kind == dynamics::PhaseKind::swing && ph.step_index == 2) {
      t_push = ph.t_begin + 0.2;
      touchdown = ph.t_end;
    }
  }
  RecedingHorizonController ctrl(plan, dynamics::escher_like(), push_settings());
  const dynamics::RobotDescription robot = dynamics::escher_like();
  const double w = std::sqrt(dynamics::kGravity / robot.com_height);
  Eigen::Vector2d x(0.0, 0.0), v(0.0, 0.0);
  const double dt = 0.005;
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  bool have_last = false;
  double max_jump = 0.0;
  Eigen::Vector3d before_touchdown = Eigen::Vector3d::Zero();
  for (int i = 0; i * dt < touchdown + 0.05; ++i) {
    const double t = i * dt;
    const ControllerCommand cmd = ctrl.update(t, Eigen::Vector3d(x.x(), x.y(), robot.com_height),
                                              Eigen::Vector3d(v.x(), v.y(), 0.0));
    const SwingFoot sf = ctrl.swing_foot(t);
    if (sf.swinging && sf.step == 2) {
      if (have_last) max_jump = std::max(max_jump, (sf.position - last).norm());
      last = sf.position;
      have_last = true;
      before_touchdown = sf.position;
    }
    const Eigen::Vector2d f =
        (t >= t_push && t < t_push + 0.1) ? Eigen::Vector2d(270.0, 0.0) : Eigen::Vector2d::Zero();
    const Eigen::Vector2d eq = cmd.vrp - f / (robot.mass * w * w);
    const double c = std::cosh(w * dt), s = std::sinh(w * dt);
    const Eigen::Vector2d d = x - eq;
    x = eq + c * d + s / w * v;
    v = w * s * d + c * v;
  }
  ASSERT_TRUE(have_last);
  // The step moved (the push) and the foot lands on the moved step without jumping.
  EXPECT_GT((ctrl.plan().steps[2].position - plan.steps[2].position).norm(), 0.02);
  EXPECT_LT((before_touchdown.head<2>() - ctrl.plan().steps[2].position.head<2>()).norm(), 0.005);
  EXPECT_LT(max_jump, 0.02);  // per 5 ms tick
}

TEST(RecedingHorizon, InvalidSettingsThrow) {
  const FootstepPlan plan = dynamics::straight_walking(2, 0.3, 0.25);
  RecedingHorizonSettings s;
  s.solve_period = 0.0;
  EXPECT_THROW(RecedingHorizonController(plan, dynamics::escher_like(), s), std::invalid_argument);
  s = RecedingHorizonSettings{};
  s.bnb.time_limit_s = 1.0;
  EXPECT_THROW(RecedingHorizonController(plan, dynamics::escher_like(), s), std::invalid_argument);
  RecedingHorizonController ok(plan, dynamics::escher_like(), RecedingHorizonSettings{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ok.update(0.0, Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Zero()),
               std::invalid_argument);
}

}  // namespace
}  // namespace fmpc::mpc
