// The ESCHER-like chapter 2 walk and pushes on the full body (data/sims/escher_wbc_*.yaml: the
// chapter 2 MPC driving the whole-body controller on the rigid-body ESCHER-like humanoid),
// through the code `fmpc sim` runs. The walk and the 210 N lateral and 270 N forward pushes are
// recovered (no fall, footholds within 3 cm of planned, slip < 2 cm) with the pushed step moved
// toward the push; the 180 N + 220 N push is not (docs/closed_loop.md): its bracket, 0.9 of it
// recovered and the full push falling, is checked so that a change in either shows up.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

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
  EXPECT_EQ(s.wbc->qp_failed, 0);
}

// The shipped config with its push force scaled, in a temporary folder.
std::string scaled_two_push(double scale) {
  std::ifstream in(sims("escher_wbc_push_lateral_180n_forward_220n.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string force = "force: [220, 180]";
  const std::size_t at = text.find(force);
  EXPECT_NE(at, std::string::npos);
  if (at != std::string::npos)
    text.replace(
        at, force.size(),
        "force: [" + std::to_string(220 * scale) + ", " + std::to_string(180 * scale) + "]");
  const std::string robot = "robot: data/robots/escher.urdf";
  const std::size_t r = text.find(robot);
  if (r != std::string::npos)
    text.replace(r, robot.size(),
                 "robot: " + std::string(FMPC_SOURCE_DIR) + "/data/robots/escher.urdf");
  const fs::path file = fs::temp_directory_path() / "fmpc_rigid_escher_two_push.yaml";
  std::ofstream(file) << text;
  return file.string();
}

TEST(RigidEscher, WalkReachesTheEnd) { expect_walked(run(sims("escher_wbc_walk.yaml"))); }

TEST(RigidEscher, LateralPushOf210NIsRecoveredByMovingTheStepOut) {
  const fe::ClosedLoopSummary s = run(sims("escher_wbc_push_lateral_210n.yaml"));
  expect_walked(s);
  ASSERT_TRUE(s.steps[2].landed);
  EXPECT_GT(s.steps[2].achieved.y() - s.steps[2].nominal.y(), 0.10);
}

TEST(RigidEscher, ForwardPushOf270NIsRecoveredByMovingTheStepForward) {
  const fe::ClosedLoopSummary s = run(sims("escher_wbc_push_forward_270n.yaml"));
  expect_walked(s);
  ASSERT_TRUE(s.steps[2].landed);
  EXPECT_GT(s.steps[2].achieved.x() - s.steps[2].nominal.x(), 0.10);
}

TEST(RigidEscher, TwoDirectionPushIsRecoveredAtNinetyPercentAndFallsInFull) {
  const std::string scaled = scaled_two_push(0.9);
  const fe::ClosedLoopSummary part = run(scaled);
  expect_walked(part);
  const fe::ClosedLoopSummary full = run(sims("escher_wbc_push_lateral_180n_forward_220n.yaml"));
  EXPECT_TRUE(full.fell);
  EXPECT_EQ(full.fall_reason, "base_height");
  fs::remove(scaled);
}

}  // namespace
