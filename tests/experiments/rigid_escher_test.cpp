// The ESCHER-like chapter 2 walk and pushes on the full body (data/sims/escher_wbc_*.yaml: the
// chapter 2 MPC driving the whole-body controller on the rigid-body ESCHER-like humanoid),
// through the code `fmpc sim` runs. The walk and the three pushes of Figures 2.19-2.21 (210 N
// lateral, 180 N lateral + 220 N forward, 270 N forward) are recovered (no fall, footholds
// within 3 cm of planned, slip < 2 cm) with the pushed step moved toward the push; each test
// prints the pushed step's adjustment for docs/closed_loop.md's table beside the
// dissertation's 14.0, 16.2 and 24.6 cm. Each pushed step must land within 3 cm of where the
// same MPC puts it on the reduced-order simulator at the same stance width (the whole-body
// layer realizing the MPC's CMP; at the default momentum weight the lateral
// push's step was 7.6 cm off and the forward push's 15.7 cm, docs/closed_loop.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "fmpc/experiments/closed_loop.hpp"

namespace {

namespace fe = fmpc::experiments;
namespace fs = std::filesystem;

std::string sims(const std::string& name) {
  return std::string(FMPC_SOURCE_DIR) + "/data/sims/" + name;
}

fe::ClosedLoopSummary run(const std::string& file) {
  const fe::ClosedLoopSummary s =
      fe::run_closed_loop(fe::load_closed_loop_config(file), fe::RunOptions{false, false}).summary;
  std::cout << fs::path(file).filename().string() << ": fell " << s.fell << " (" << s.fall_reason
            << "), max step adjustment " << s.max_step_adjustment_m << " m";
  if (s.wbc)
    std::cout << ", max foothold error " << s.wbc->max_foothold_error_m << " m, stance slip "
              << s.wbc->max_stance_slip_m << " m";
  std::cout << "\n";
  return s;
}

void expect_walked(const fe::ClosedLoopSummary& s) {
  ASSERT_TRUE(s.wbc.has_value());
  EXPECT_FALSE(s.fell) << s.fall_reason << " at " << s.fall_time_s.value_or(-1.0);
  ASSERT_EQ(s.steps.size(), 6u);
  for (const fe::StepRecord& st : s.steps) {
    EXPECT_TRUE(st.landed) << "step " << st.index;
    if (!st.landed) continue;
    EXPECT_LT((st.achieved.head<2>() - st.planned.head<2>()).norm(), 0.03) << st.index;
  }
  EXPECT_LT(s.wbc->max_stance_slip_m, 0.02);
  EXPECT_GT(s.wbc->min_base_height_m, 0.8 * s.wbc->standing_base_height_m);
  EXPECT_EQ(s.wbc->qp_failed, 0);
}

// The pushed step (step 2, the third) against its nominal foothold, printed.
Eigen::Vector2d pushed_step_adjustment(const fe::ClosedLoopSummary& s) {
  const Eigen::Vector2d d = s.steps[2].achieved.head<2>() - s.steps[2].nominal.head<2>();
  std::cout << "pushed step moved " << 100.0 * d.norm() << " cm (" << 100.0 * d.x() << " forward, "
            << 100.0 * d.y() << " out)\n";
  return d;
}

// The independent reference: the same push and MPC on the reduced-order simulator
// (data/sims/escher_mpc_push_*.yaml, point mass, CoP and CMP clipped to their limits), at the
// full body's 0.18 m stance instead of its 0.25 m. Returns the pushed step's adjustment.
Eigen::Vector2d reduced_order_adjustment(const std::string& push) {
  std::ifstream in(sims("escher_mpc_" + push + ".yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"step_width: 0.25", "step_width: 0.18"},
        {"robot: ../robots/", "robot: " + std::string(FMPC_SOURCE_DIR) + "/data/robots/"}}) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const fs::path file = fs::temp_directory_path() / ("fmpc_rigid_escher_reduced_" + push + ".yaml");
  std::ofstream(file) << text;
  const fe::ClosedLoopSummary s =
      fe::run_closed_loop(fe::load_closed_loop_config(file.string()), fe::RunOptions{false, false})
          .summary;
  fs::remove(file);
  EXPECT_FALSE(s.fell);
  const Eigen::Vector2d d = s.steps.at(2).achieved.head<2>() - s.steps.at(2).nominal.head<2>();
  std::cout << "reduced-order " << push << ": pushed step moved " << 100.0 * d.norm() << " cm ("
            << 100.0 * d.x() << " forward, " << 100.0 * d.y() << " out)\n";
  return d;
}

// Unpushed, the MPC also keeps every step within 3 cm of its nominal foothold (its
// reduced-order run moves them by about 1 cm), so what a push moves is the push's doing.
TEST(RigidEscher, WalkReachesTheEndNearTheNominalSteps) {
  const fe::ClosedLoopSummary s = run(sims("escher_wbc_walk.yaml"));
  expect_walked(s);
  EXPECT_LE(s.max_step_adjustment_m, 0.03);
}

TEST(RigidEscher, LateralPushOf210NIsRecoveredByMovingTheStepOut) {
  const fe::ClosedLoopSummary s = run(sims("escher_wbc_push_lateral_210n.yaml"));
  expect_walked(s);
  ASSERT_TRUE(s.steps[2].landed);
  const Eigen::Vector2d d = pushed_step_adjustment(s);
  EXPECT_GT(d.y(), 0.10);
  EXPECT_LT((d - reduced_order_adjustment("push_lateral_210n")).norm(), 0.03);
}

TEST(RigidEscher, ForwardPushOf270NIsRecoveredByMovingTheStepForward) {
  const fe::ClosedLoopSummary s = run(sims("escher_wbc_push_forward_270n.yaml"));
  expect_walked(s);
  ASSERT_TRUE(s.steps[2].landed);
  const Eigen::Vector2d d = pushed_step_adjustment(s);
  EXPECT_GT(d.x(), 0.10);
  EXPECT_LT((d - reduced_order_adjustment("push_forward_270n")).norm(), 0.03);
}

// Figure 2.20: the step moves both forward and out, toward the push.
TEST(RigidEscher, TwoDirectionPushOf180NAnd220NIsRecoveredByMovingTheStepForwardAndOut) {
  const fe::ClosedLoopSummary s = run(sims("escher_wbc_push_lateral_180n_forward_220n.yaml"));
  expect_walked(s);
  ASSERT_TRUE(s.steps[2].landed);
  const Eigen::Vector2d d = pushed_step_adjustment(s);
  EXPECT_GT(d.x(), 0.05);
  EXPECT_GT(d.y(), 0.05);
  EXPECT_LT((d - reduced_order_adjustment("push_lateral_180n_forward_220n")).norm(), 0.03);
}

}  // namespace
